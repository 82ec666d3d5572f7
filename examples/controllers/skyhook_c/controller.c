/* Skyhook damping as an out-of-tree damperctl controller (docs/CONTROLLERS.md).
 *
 * Plant: quarter_car (controller.yaml). y[0] body acceleration [m/s^2], y[1] suspension travel [m];
 * force[0] the actuator force [N], positive pushing the body up and the wheel down.
 * The body velocity is not measured: it is the body acceleration integrated by a leaky integrator
 * (a first-order high-pass at 0.2 Hz removes the drift a sensor bias would give), and the force is
 * the skyhook force -c_sky * v_body. The firmware clamps the force to the manifest's u_max. */
#include <math.h>
#include <stddef.h>

#include "controller.h"

#define C_SKY 2500.0f   /* [N s/m] skyhook damping */
#define F_LEAK_HZ 0.2f  /* [Hz] leak of the velocity estimate */

static float v_body; /* [m/s] estimated body velocity */

void controller_oot_init(void)
{
    v_body = 0.0f;
}

const char *controller_oot_test(uint8_t ny, uint8_t nu)
{
    if (ny != 2u || nu != 1u) {
        return "skyhook_c needs ny = 2 (body_acc, susp_travel) and nu = 1";
    }
    return NULL;
}

void controller_oot_update(const float *y, uint8_t ny, float *force, float *voltage, uint8_t nu)
{
    const float dt = FW_DT_S;
    const float leak = 1.0f - 2.0f * 3.14159265f * F_LEAK_HZ * dt;
    (void)ny;
    (void)nu;
    (void)voltage; /* a force actuator: no voltage */
    v_body = leak * v_body + dt * y[0];
    force[0] = -C_SKY * v_body;
}
