/* Cortex-M4F link check: the core plus the fixture gains must link bare-metal
 * (newlib, nosys) and use no double-precision helpers. Never run, only linked. */
#include "fw_app.h"
#include "fixture_gains.h"

static fw_app_t app;
static volatile float sink;

int main(void)
{
    fw_sample_t s = {0, 0, 2, {1.0f, 0.01f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f}};
    fw_command_t cmd;
    fw_status_t st;
    (void)fw_app_init(&app, &fixture_clipped_gains);
    for (;;) {
        s.seq++;
        if (fw_app_on_sample(&app, &s, &cmd)) {
            sink = cmd.force[0] + cmd.voltage[0];
        }
        (void)fw_app_on_missed_period(&app, 0, &cmd);
        fw_app_status(&app, 0, &st);
    }
}
