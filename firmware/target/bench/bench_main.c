/* Target cost bench (QEMU mps2-an386, Cortex-M4F): runs one controller step of every design in
 * fw_designs[] between two marker calls, so that QEMU's instruction trace (-singlestep -d exec)
 * gives the instructions of each step (firmware/target/tools/target_cost.py counts them).
 * Regions, in this order: calibration (empty), then per design: "controller" (controller_update:
 * the state-space update, saturation and checks), "app" (fw_app_on_sample: supervisor + controller
 * + command), "can_io" (CAN receive of the sample's frames + command frames), "can_io_tagged" (the
 * same in a keyed run: the sample's SENSOR_TAG verified, the command's ACT_TAG made). Deterministic: no
 * interrupts, fixed inputs. Names and dimensions go to the semihosting console. After the designs:
 * one SipHash-2-4 of 73 bytes, then the authenticated run's per-step work (auth/run_auth.c): verifying a
 * SENSORS encoding (65 bytes with its tag) and signing a COMMANDS encoding (74 bytes). */
#include <stddef.h>
#include <stdint.h>

#include "controller.h"
#include "fw_app.h"
#include "fw_can.h"
#include "fw_gains.h"
#include "preview.h"
#include "semihost.h"
#include "run_auth.h"
#include "siphash.h"

static fw_app_t app;
static controller_t ctl;
static fw_can_rx_t can_rx;
static fw_can_tx_t can_tx;
static run_auth_t can_auth;
static volatile float sink;

__attribute__((noinline)) void bench_begin(uint32_t tag)
{
    __asm volatile("" : : "r"(tag) : "memory");
}

__attribute__((noinline)) void bench_end(uint32_t tag)
{
    __asm volatile("" : : "r"(tag) : "memory");
}

/* Inputs inside the design's sensor range (so the supervisor lets the step run). */
static void make_input(const fw_gains_t *g, uint32_t k, fw_sample_t *s)
{
    unsigned i;
    s->utime = (int64_t)k * FW_PERIOD_US;
    s->seq = (int64_t)k;
    s->n_y = (int8_t)g->ny;
    for (i = 0; i < FW_MAX_NY; i++) {
        s->y[i] = 0.0f;
    }
    for (i = 0; i < g->ny; i++) {
        const float mid = 0.5f * (g->y_min[i] + g->y_max[i]);
        const float span = g->y_max[i] - g->y_min[i];
        s->y[i] = mid + span * 0.01f * (float)((k + i) % 7u) / 7.0f;
    }
}

static void put(const char *s) { semihost_write0(s); }

static bool strcmp_eq(const char *a, const char *b)
{
    while (*a != '\0' && *a == *b) {
        a++;
        b++;
    }
    return *a == *b;
}
static void put_u(uint32_t v) { semihost_write_u32(v); }

int main(void)
{
    unsigned d;
    put("bench: designs ");
    put_u(fw_n_designs);
    put("\n");
    bench_begin(0u);
    bench_end(0u);
    for (d = 0; d < fw_n_designs; d++) {
        const fw_gains_t *g = fw_designs[d];
        controller_output_t out;
        fw_sample_t s;
        fw_command_t cmd;
        fw_can_frame_t frames[FW_CAN_N_SENSOR], act[FW_CAN_CMD_MAX_FRAMES];
        fw_can_config_t cfg;
        unsigned k, n;
        uint32_t step;

        put("design ");
        put_u(d);
        put(" ");
        put(g->name);
        put(" nx ");
        put_u(g->nx);
        put(" ny ");
        put_u(g->ny);
        put(" nu ");
        put_u(g->nu);
        put(" kind ");
        put_u(g->output_kind);
        put(" a_len ");
        put_u(g->nx ? ss_controller_a_len(g) : 0u);
        put(" nw ");
        put_u(ss_controller_nw(g));
        put("\n");

        /* the controller step alone, after two warm-up steps */
        controller_init(&ctl, controller_type_for(g), g);
        for (step = 0; step < 3u; step++) {
            make_input(g, step, &s);
            if (step == 2u) {
                bench_begin(1u + 4u * d);
            }
            (void)controller_update(&ctl, s.y, &out);
            if (step == 2u) {
                bench_end(1u + 4u * d);
            }
            sink = out.force[0];
        }

        /* the whole firmware step: sequence, supervisor, controller, command */
        (void)fw_app_init(&app, g);
        for (step = 0; step < 3u; step++) {
            make_input(g, step, &s);
            if (step == 2u) {
                bench_begin(2u + 4u * d);
            }
            (void)fw_app_on_sample(&app, &s, &cmd);
            if (step == 2u) {
                bench_end(2u + 4u * d);
            }
            sink = cmd.force[0];
        }

        /* CAN I/O of one step: decode the sample's frames, encode the command */
        fw_can_rx_init(&can_rx);
        fw_can_tx_init(&can_tx);
        for (step = 0; step < 3u; step++) {
            make_input(g, step, &s);
            n = fw_can_encode_sample((uint8_t)step, g->ny, s.y, frames);
            if (step == 2u) {
                bench_begin(3u + 4u * d);
            }
            for (k = 0; k < n; k++) {
                (void)fw_can_rx_frame(&can_rx, &frames[k], 0, &s, &cfg);
            }
            (void)fw_can_tx_command(&can_tx, &cmd, act);
            if (step == 2u) {
                bench_end(3u + 4u * d);
            }
            sink = (float)act[0].data[0];
        }

        /* the same in a keyed run: SENSOR_TAG verified before the sample is taken, ACT_TAG made */
        {
            uint8_t secret[RUN_AUTH_KEY_FILE_BYTES];
            for (k = 0; k < sizeof secret; k++) secret[k] = (uint8_t)(k * 17u + 9u);
            run_auth_init(&can_auth, secret);
        }
        fw_can_rx_init(&can_rx);
        fw_can_tx_init(&can_tx);
        can_rx.auth = &can_auth;
        can_tx.auth = &can_auth;
        for (step = 0; step < 3u; step++) {
            fw_can_frame_t tagged[FW_CAN_N_SENSOR + 1u];
            make_input(g, step, &s);
            n = fw_can_encode_sample((uint8_t)step, g->ny, s.y, tagged);
            fw_can_encode_tag(FW_CAN_ID_SENSOR_TAG, (uint8_t)step, (uint8_t)n,
                              fw_can_frames_tag(&can_auth, FW_CAN_TAG_DOMAIN_SAMPLE, (int64_t)step, tagged, n),
                              &tagged[n]);
            if (step == 2u) {
                bench_begin(4u + 4u * d);
            }
            for (k = 0; k <= n; k++) {
                (void)fw_can_rx_frame(&can_rx, &tagged[k], 0, &s, &cfg);
            }
            (void)fw_can_tx_command(&can_tx, &cmd, act);
            if (step == 2u) {
                bench_end(4u + 4u * d);
            }
            sink = (float)act[0].data[0] + (float)s.y[0];
        }
    }
    {
        /* issue 21: one SipHash-2-4 tag over a SENSORS-sized message (its 57 encoded bytes and
         * 16 bytes of run identity), what the authenticated run adds per message */
        static uint8_t msg[73];
        uint8_t kb[16];
        fw_siphash_key_t key;
        uint64_t tag;
        unsigned i;
        for (i = 0; i < sizeof kb; i++) kb[i] = (uint8_t)(i * 11u + 3u);
        for (i = 0; i < sizeof msg; i++) msg[i] = (uint8_t)(i * 7u);
        fw_siphash_key(&key, kb);
        put("siphash bytes 73\n");
        bench_begin(1u + 4u * fw_n_designs);
        tag = fw_siphash24(&key, msg, sizeof msg);
        bench_end(1u + 4u * fw_n_designs);
        sink = (float)(unsigned)(tag & 0xFFu);
    }
    {
        /* the authenticated run (docs/INTERFACES.md): per step, one SENSORS verified (its 65-byte
         * encoding, auth_tag last) and one COMMANDS signed (74 bytes) */
        static uint8_t sensors[65], command[74], secret[RUN_AUTH_KEY_FILE_BYTES];
        static run_auth_t auth;
        unsigned i;
        bool ok;
        for (i = 0; i < sizeof secret; i++) secret[i] = (uint8_t)(i * 13u + 5u);
        for (i = 0; i < sizeof sensors; i++) sensors[i] = (uint8_t)(i * 5u + 1u);
        for (i = 0; i < sizeof command; i++) command[i] = (uint8_t)(i * 3u + 2u);
        run_auth_init(&auth, secret);
        (void)run_auth_sign(&auth, sensors, sizeof sensors);
        put("auth verify 65 sign 74\n");
        bench_begin(2u + 4u * fw_n_designs);
        ok = run_auth_verify(&auth, sensors, sizeof sensors);
        bench_end(2u + 4u * fw_n_designs);
        sink = ok ? 1.0f : 0.0f;
        bench_begin(3u + 4u * fw_n_designs);
        (void)run_auth_sign(&auth, command, sizeof command);
        bench_end(3u + 4u * fw_n_designs);
        sink = (float)command[70];
    }
    {
        /* issue 23: the road preview of every design that has one (fw_previews): a ROAD_PREVIEW
         * frame of 61 points 5 cm apart at 20 m/s taken (fw_app_on_preview: the HAL's callback,
         * checks and copy), then the firmware step right after it (fw_app_on_sample of the design
         * with its preview: supervisor, feedback, FW_PREVIEW_CHUNK samples of the frame resampled
         * into the buffer, the feedforward over a full buffer mid-fade, command): the preview
         * controller's worst step is the two together */
        static fw_preview_frame_t fr;
        unsigned p, j;
        uint32_t step;
        fr.speed_mps = 20.0f;
        fr.spacing_m = 0.05f;
        fr.n_tracks = 1;
        fr.n_points = 61;
        fr.valid = 1;
        for (j = 0; j < 61u; j++) {
            fr.height[0][j] = 0.001f * (float)(j % 11u);
        }
        for (p = 0; p < fw_n_previews; p++) {
            const fw_preview_gains_t *pg = fw_previews[p];
            const fw_gains_t *g = NULL;
            fw_sample_t s;
            fw_command_t cmd;
            uint32_t at;
            for (j = 0; j < fw_n_designs; j++) {
                if (fw_designs[j]->name == pg->design || strcmp_eq(fw_designs[j]->name, pg->design)) {
                    g = fw_designs[j];
                }
            }
            put("preview ");
            put(pg->design);
            put(" taps ");
            put_u(pg->n_taps);
            put(" nu ");
            put_u(pg->nu);
            put(" points 61\n");
            (void)fw_app_init(&app, g);
            (void)fw_app_set_preview(&app, pg);
            /* a wheelbase preview (which ignores frames) covers its horizon once its estimator
             * has run a wheelbase (pg->delay steps): measured at a frame step after that */
            at = 40u + 10u * (((uint32_t)pg->delay + 9u) / 10u);
            for (step = 0; step < at + 2u; step++) {
                const bool frame = (step % 10u) == 0u;
                const bool measured = step == at;
                make_input(g, step, &s);
                if (frame) {
                    fr.utime = (int64_t)step * FW_PERIOD_US;
                    fr.measured_utime = fr.utime;
                    if (measured) {
                        bench_begin(4u * fw_n_designs + 4u + 2u * p);
                    }
                    fw_app_on_preview(&app, &fr);
                    if (measured) {
                        bench_end(4u * fw_n_designs + 4u + 2u * p);
                    }
                }
                if (measured) {
                    app.preview.alpha = 0.5f; /* mid-fade: the full arithmetic */
                    bench_begin(4u * fw_n_designs + 5u + 2u * p);
                }
                (void)fw_app_on_sample(&app, &s, &cmd);
                if (measured) {
                    bench_end(4u * fw_n_designs + 5u + 2u * p);
                }
                sink = cmd.force[0];
            }
        }
    }
    put("bench: done\n");
    semihost_exit(0);
}
