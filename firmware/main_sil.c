/* damperctl-fw: the firmware core in a Linux process, talking LCM (SIL).
 * CLI and protocol: docs/INTERFACES.md ("Firmware command line", "Lockstep protocol"). */
#define _GNU_SOURCE /* sigaction, clock_gettime under -std=c99 */
#include <errno.h>
#include <inttypes.h>
#include <limits.h>
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fw_app.h"
#include "fw_gains.h"
#include "hal.h"
#include "fw_posix.h"
#include "hal_lcm.h"
#include "key_file.h"
#include "rt_posix.h"

#define DEFAULT_LCM_URL "udpm://239.255.76.67:7667?ttl=0"
#define DEFAULT_STATUS_EVERY 1000
#define STARTUP_STATUS_PERIOD_NS (50LL * 1000000LL) /* [ns] INIT heartbeat, see INTERFACES.md */

#define DEFAULT_PEER_TIMEOUT_MS 1000

#define EXIT_USAGE 2
#define EXIT_LCM 3
#define EXIT_PEER_DEAD 4 /* lockstep: no sample for --peer-timeout-ms (simulator dead) */

typedef enum { MODE_LOCKSTEP, MODE_REALTIME } run_mode_t;

typedef struct {
    const char *lcm_url;
    const char *controller;
    run_mode_t mode;
    long status_every;   /* 0: only at start-up, on transitions and at exit */
    long peer_timeout_ms; /* lockstep: no sample for this long after the first -> exit 4; 0: never */
    bool list;
    long rt_priority;    /* realtime mode: SCHED_FIFO priority, 0: do not ask */
    const char *latency_json; /* realtime mode: wake-up latency and overruns written here at exit */
    const char *auth_key_file; /* the run's key and run id (docs/INTERFACES.md "Authenticated run") */
} options_t;

typedef struct {
    fw_app_t *app;
    hal_t hal;
    long status_every;
    int64_t peer_timeout_ns;
    int64_t status_seq;
    long send_failures;
    rt_latency_t *latency;  /* realtime mode: wake-up latency of each period */
    int64_t periods;
} loop_t;

/* Static storage: the same core runs on a target without heap. */
static fw_app_t app;
static hal_lcm_t hal_lcm;
static rt_latency_t latency;
static volatile sig_atomic_t stop_requested = 0;

static void on_stop_signal(int signo)
{
    (void)signo;
    stop_requested = 1;
}

static int64_t wall_time_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000LL + ts.tv_nsec / 1000;
}

static void usage(FILE *out)
{
    fprintf(out,
            "usage: damperctl-fw --controller NAME|passive [--lcm-url URL]\n"
            "                    [--mode lockstep|realtime] [--status-every N]\n"
            "                    [--peer-timeout-ms MS] [--rt-priority P] [--latency-json FILE]\n"
            "                    [--auth-key-file FILE] [--list] [--help]\n"
            "  --controller NAME  design from fw_designs[] (see --list), or passive (0 N, 0 V)\n"
            "  --lcm-url URL      LCM provider URL (default %s)\n"
            "  --mode MODE        lockstep: one step per SENSORS sample (default);\n"
            "                     realtime: own %d Hz clock, steps on the latest sample\n"
            "  --status-every N   CONTROLLER_STATUS every N steps (default %d; 0: only at start,\n"
            "                     on state transitions and at exit)\n"
            "  --peer-timeout-ms MS  lockstep: after the first sample, no sample for MS ms means the\n"
            "                     simulator is dead: command passive, publish the status, exit 4\n"
            "                     (default %d; 0: wait for ever)\n"
            "  --rt-priority P    realtime: SCHED_FIFO priority 1..99 (default %d; 0: normal scheduler);\n"
            "                     memory is locked too; refused (not root, rlimits) -> a message, runs on\n"
            "  --latency-json F   realtime: write the wake-up latency [us] {p50,p99,p999,max}, overruns\n"
            "                     and steps to F at exit\n"
            "  --auth-key-file F  the run's secret: 16-byte SipHash key then 8-byte run id, a file of\n"
            "                     this user with mode 0600 (damperctl run writes one per case). SENSORS\n"
            "                     whose tag does not verify are dropped and counted (rx_forged);\n"
            "                     COMMANDS and CONTROLLER_STATUS are tagged (default: unkeyed, tags 0)\n"
            "  --list             print the compiled-in designs and exit\n"
            "exit: 0 ok, 1 invalid design gains / runtime error, 2 bad command line, 3 LCM unavailable,\n"
            "      4 simulator dead (lockstep: no sample for the peer timeout)\n",
            DEFAULT_LCM_URL, FW_RATE_HZ, DEFAULT_STATUS_EVERY, DEFAULT_PEER_TIMEOUT_MS, RT_DEFAULT_PRIORITY);
}

static int usage_error(const char *option, const char *value, const char *why)
{
    if (value != NULL) {
        fprintf(stderr, "damperctl-fw: %s '%s': %s\n", option, value, why);
    } else {
        fprintf(stderr, "damperctl-fw: %s: %s\n", option, why);
    }
    fprintf(stderr, "try damperctl-fw --help\n");
    return EXIT_USAGE;
}

/* Returns -1 to go on, else the exit code. Accepts "--opt value" and "--opt=value". */
static int parse_options(int argc, char **argv, options_t *opt)
{
    int i;
    opt->lcm_url = DEFAULT_LCM_URL;
    opt->controller = NULL;
    opt->mode = MODE_LOCKSTEP;
    opt->status_every = DEFAULT_STATUS_EVERY;
    opt->peer_timeout_ms = DEFAULT_PEER_TIMEOUT_MS;
    opt->list = false;
    opt->rt_priority = RT_DEFAULT_PRIORITY;
    opt->latency_json = NULL;
    opt->auth_key_file = NULL;

    for (i = 1; i < argc; i++) {
        char name[32];
        const char *arg = argv[i];
        const char *eq = strchr(arg, '=');
        const char *value = NULL;
        size_t name_len = (eq != NULL) ? (size_t)(eq - arg) : strlen(arg);
        bool takes_value;

        if (strncmp(arg, "--", 2) != 0 || name_len >= sizeof(name)) {
            return usage_error("argument", arg, "unknown option");
        }
        memcpy(name, arg, name_len);
        name[name_len] = '\0';

        takes_value = strcmp(name, "--lcm-url") == 0 || strcmp(name, "--controller") == 0 ||
                      strcmp(name, "--mode") == 0 || strcmp(name, "--status-every") == 0 ||
                      strcmp(name, "--peer-timeout-ms") == 0 || strcmp(name, "--rt-priority") == 0 ||
                      strcmp(name, "--latency-json") == 0 || strcmp(name, "--auth-key-file") == 0;
        if (!takes_value) {
            if (eq != NULL) {
                return usage_error(name, eq + 1, "option takes no value");
            }
            if (strcmp(name, "--help") == 0 || strcmp(name, "-h") == 0) {
                usage(stdout);
                return 0;
            }
            if (strcmp(name, "--list") == 0) {
                opt->list = true;
                continue;
            }
            return usage_error("option", name, "unknown option");
        }
        if (eq != NULL) {
            value = eq + 1;
        } else if (i + 1 < argc) {
            value = argv[++i];
        } else {
            return usage_error(name, NULL, "missing value");
        }

        if (strcmp(name, "--lcm-url") == 0) {
            if (value[0] == '\0') {
                return usage_error(name, value, "empty URL");
            }
            opt->lcm_url = value;
        } else if (strcmp(name, "--controller") == 0) {
            opt->controller = value;
        } else if (strcmp(name, "--latency-json") == 0) {
            if (value[0] == '\0') {
                return usage_error(name, value, "empty file name");
            }
            opt->latency_json = value;
        } else if (strcmp(name, "--auth-key-file") == 0) {
            if (value[0] == '\0') {
                return usage_error(name, value, "empty file name");
            }
            opt->auth_key_file = value;
        } else if (strcmp(name, "--rt-priority") == 0) {
            char *end = NULL;
            long n;
            errno = 0;
            n = strtol(value, &end, 10);
            if (value[0] == '\0' || *end != '\0' || errno != 0 || n < 0 || n > 99) {
                return usage_error(name, value, "expected 0..99");
            }
            opt->rt_priority = n;
        } else if (strcmp(name, "--mode") == 0) {
            if (strcmp(value, "lockstep") == 0) {
                opt->mode = MODE_LOCKSTEP;
            } else if (strcmp(value, "realtime") == 0) {
                opt->mode = MODE_REALTIME;
            } else {
                return usage_error(name, value, "expected lockstep or realtime");
            }
        } else { /* --status-every, --peer-timeout-ms */
            char *end = NULL;
            long n;
            errno = 0;
            n = strtol(value, &end, 10);
            if (value[0] == '\0' || *end != '\0' || errno != 0 || n < 0 || n > INT32_MAX) {
                return usage_error(name, value, "expected an integer >= 0");
            }
            if (strcmp(name, "--status-every") == 0) {
                opt->status_every = n;
            } else {
                opt->peer_timeout_ms = n;
            }
        }
    }
    return -1;
}

static void list_designs(void)
{
    unsigned i;
    for (i = 0; i < fw_n_designs; i++) {
        const fw_gains_t *g = fw_designs[i];
        printf("%-24s nx=%u ny=%u nu=%u output=%s hash=%s\n", g->name, (unsigned)g->nx,
               (unsigned)g->ny, (unsigned)g->nu,
               fw_posix_output_kind_name(g->output_kind),
               g->input_hash != NULL ? g->input_hash : "-");
    }
}

static void publish_status(loop_t *loop)
{
    fw_status_t status;
    fw_app_status(loop->app, wall_time_us(), &status);
    status.seq = loop->status_seq++;
    if (loop->hal.send_status(loop->hal.ctx, &status) != 0) {
        loop->send_failures++;
    }
}

static void send_command(loop_t *loop, const fw_command_t *cmd)
{
    if (loop->hal.send_command(loop->hal.ctx, cmd) != 0) {
        loop->send_failures++;
    }
}

static int32_t clamp_ns(int64_t ns)
{
    return (int32_t)(ns > INT32_MAX ? INT32_MAX : (ns < 0 ? 0 : ns));
}

/* Status after a step: on a transition or every status_every steps. */
static void maybe_publish_status(loop_t *loop, int64_t count)
{
    const bool transition = fw_app_take_transition(loop->app);
    if (transition || (loop->status_every > 0 && count % loop->status_every == 0)) {
        publish_status(loop);
    }
}

/* Lockstep: answer each sample as fast as possible; the sim waits for the command.
 * A sample that repeats the last seq is the simulator asking again (its sample or our command
 * was lost): answer it with the same command, without stepping, and publish the status (the
 * simulator asks for the end-of-run status that way). Older samples are late duplicates:
 * dropped (counted by the core). No sample for peer_timeout_ns once running: the simulator is
 * dead, command passive, exit EXIT_PEER_DEAD (the caller publishes the final status). */
static int run_lockstep(loop_t *loop)
{
    int64_t next_startup_status = loop->hal.now_ns(loop->hal.ctx);
    int64_t last_rx = 0;

    while (!stop_requested) {
        fw_sample_t sample;
        fw_command_t cmd;
        int64_t timeout_ns = -1; /* after start-up: wait for samples or a signal */
        hal_rx_t rx;
        const int64_t now = loop->hal.now_ns(loop->hal.ctx);

        if (fw_app_state(loop->app) == FW_STATE_INIT) {
            if (now >= next_startup_status) {
                publish_status(loop);
                next_startup_status = now + STARTUP_STATUS_PERIOD_NS;
            }
            timeout_ns = next_startup_status - now;
        } else if (loop->peer_timeout_ns > 0) {
            timeout_ns = last_rx + loop->peer_timeout_ns - now;
            if (timeout_ns <= 0) {
                fw_app_on_peer_lost(loop->app, wall_time_us(), &cmd);
                send_command(loop, &cmd);
                (void)fw_app_take_transition(loop->app);
                fprintf(stderr,
                        "damperctl-fw: simulator dead (no SENSORS for %lld ms after sample %lld): "
                        "passive, exit %d\n",
                        (long long)(loop->peer_timeout_ns / 1000000LL),
                        (long long)loop->app->last_sample_seq, EXIT_PEER_DEAD);
                return EXIT_PEER_DEAD;
            }
        }
        rx = loop->hal.receive(loop->hal.ctx, &sample, timeout_ns);
        if (rx == HAL_RX_ERROR) {
            fprintf(stderr, "damperctl-fw: LCM receive failed\n");
            return 1;
        }
        if (rx == HAL_RX_SAMPLE) {
            const int64_t t0 = loop->hal.now_ns(loop->hal.ctx);
            last_rx = t0;
            if (fw_app_resend(loop->app, &sample, &cmd)) {
                /* asked again: a protocol request, not a duplicate (rx_duplicate stays) */
                send_command(loop, &cmd);
                publish_status(loop);
            } else if (fw_app_on_sample(loop->app, &sample, &cmd)) {
                const int64_t t1 = loop->hal.now_ns(loop->hal.ctx);
                send_command(loop, &cmd); /* first: the sim is blocked on it */
                fw_app_note_step_time(loop->app, clamp_ns(t1 - t0));
                maybe_publish_status(loop, loop->app->steps);
            }
        }
    }
    return 0;
}

/* Real time: own clock at FW_RATE_HZ (absolute deadlines, no drift), step on the
 * latest sample of the period, FAULT_STALE after FW_STALE_PERIODS empty periods. */
static int run_realtime(loop_t *loop)
{
    const int64_t period_ns = FW_PERIOD_NS;
    int64_t next_tick = loop->hal.now_ns(loop->hal.ctx) + period_ns;
    int64_t next_startup_status = 0;
    int64_t periods = 0;

    while (!stop_requested) {
        fw_sample_t sample, latest = {0, 0, 0, {0.0f}};
        fw_command_t cmd;
        bool got_sample = false, stepped = false;
        hal_rx_t rx;
        int64_t t0, t1, done;

        loop->hal.sleep_until_ns(loop->hal.ctx, next_tick);
        if (!stop_requested) {
            rt_latency_add(loop->latency, loop->hal.now_ns(loop->hal.ctx) - next_tick);
        }
        /* drain: older samples of this period are superseded by the newest */
        while ((rx = loop->hal.receive(loop->hal.ctx, &sample, 0)) == HAL_RX_SAMPLE) {
            latest = sample;
            got_sample = true;
        }
        if (rx == HAL_RX_ERROR) {
            fprintf(stderr, "damperctl-fw: LCM receive failed\n");
            return 1;
        }
        if (stop_requested) {
            break;
        }
        t0 = loop->hal.now_ns(loop->hal.ctx);
        if (got_sample && fw_app_on_sample(loop->app, &latest, &cmd)) {
            t1 = loop->hal.now_ns(loop->hal.ctx);
            send_command(loop, &cmd);
            fw_app_note_step_time(loop->app, clamp_ns(t1 - t0));
            stepped = true;
        }
        if (!stepped && fw_app_on_missed_period(loop->app, wall_time_us(), &cmd)) {
            send_command(loop, &cmd);
        }
        periods++;
        loop->periods = periods;
        if (fw_app_state(loop->app) == FW_STATE_INIT) {
            if (t0 >= next_startup_status) {
                publish_status(loop);
                next_startup_status = t0 + STARTUP_STATUS_PERIOD_NS;
            }
            (void)fw_app_take_transition(loop->app);
        } else {
            maybe_publish_status(loop, periods);
        }

        done = loop->hal.now_ns(loop->hal.ctx);
        next_tick += period_ns;
        if (done > next_tick) {
            /* finished after the next tick: count it once, skip the lost ticks, no burst */
            fw_app_note_overrun(loop->app);
            while (next_tick <= done) {
                next_tick += period_ns;
            }
        }
    }
    return 0;
}

/* The real-time run's own figures (make bench: out/bench/realtime.json). */
static int write_latency_json(const char *path, const loop_t *loop, const rt_setup_t *rt)
{
    FILE *f = fopen(path, "w");
    if (f == NULL) {
        return -1;
    }
    fprintf(f, "{\"program\": \"damperctl-fw\", \"rate_hz\": %d, \"sched_fifo\": %s, \"mlockall\": %s, "
            "\"rt_priority\": %d, \"rt_note\": \"%s\", \"steps\": %" PRId64 ", \"overruns\": %" PRId32
            ", \"wakeup_latency_us\": ", FW_RATE_HZ, (rt && rt->fifo) ? "true" : "false",
            (rt && rt->locked) ? "true" : "false", rt ? rt->priority : 0, rt ? rt->note : "not asked",
            loop->periods, loop->app->deadline_overruns);
    rt_latency_write_json(f, loop->latency);
    fprintf(f, "}\n");
    return fclose(f) == 0 ? 0 : -1;
}

int main(int argc, char **argv)
{
    options_t opt;
    const fw_gains_t *gains = NULL;
    const char *why;
    sigset_t wait_mask;
    loop_t loop;
    rt_setup_t rt;
    int rc;

    rc = parse_options(argc, argv, &opt);
    if (rc >= 0) {
        return rc;
    }
    if (opt.list) {
        list_designs();
        return 0;
    }
    if (opt.controller == NULL) {
        return usage_error("--controller", NULL, "missing (a design name or passive)");
    }
    if (strcmp(opt.controller, "passive") != 0) {
        gains = fw_posix_find_design(opt.controller);
        if (gains == NULL) {
            return usage_error("--controller", opt.controller, "unknown design (see --list)");
        }
    }
    why = fw_app_check_gains(gains);
    if (why != NULL || !fw_app_init(&app, gains)) {
        fprintf(stderr, "damperctl-fw: design '%s' rejected: %s\n", opt.controller,
                why != NULL ? why : "invalid");
        return 1;
    }
    if (gains != NULL) {
        /* the design's road preview feedforward, when it has one (ROAD_PREVIEW) */
        why = fw_app_set_preview(&app, fw_posix_find_preview(opt.controller));
        if (why != NULL) {
            fprintf(stderr, "damperctl-fw: design '%s' rejected: %s\n", opt.controller, why);
            return 1;
        }
    }

    /* SIGINT/SIGTERM stay blocked except while waiting in ppoll (wait_mask), so a
     * signal can never slip in between "check stop flag" and "block". LCM's own
     * receive thread masks every signal, so they are delivered to this thread. */
    fw_posix_block_stop_signals(on_stop_signal, &wait_mask);

    if (opt.mode == MODE_REALTIME && opt.rt_priority > 0) {
        rt_setup((int)opt.rt_priority, 64u * 1024u, &rt);
        rt_describe("damperctl-fw", &rt, stderr);
    }

    hal_lcm_init(&hal_lcm, &app);
    if (opt.auth_key_file != NULL) {
        uint8_t secret[KEY_FILE_BYTES];
        const char *bad = key_file_read(opt.auth_key_file, secret);
        if (bad != NULL) {
            return usage_error("--auth-key-file", opt.auth_key_file, bad);
        }
        hal_lcm_set_key(&hal_lcm, secret);
        memset(secret, 0, sizeof secret);
    }
    rc = hal_lcm_open(&hal_lcm, opt.lcm_url, &wait_mask);
    if (rc != 0) {
        fprintf(stderr,
                "damperctl-fw: cannot %s LCM on '%s'.\n"
                "LCM multicast needs a route even on one machine; add it (as root):\n"
                "    ip route add 224.0.0.0/4 dev lo\n"
                "(or run inside scripts/netns-run, which sets up a private namespace)\n",
                rc == -1 ? "create" : "subscribe with", opt.lcm_url);
        return EXIT_LCM;
    }

    loop.app = &app;
    loop.hal = hal_lcm_hal(&hal_lcm);
    loop.status_every = opt.status_every;
    loop.peer_timeout_ns = (int64_t)opt.peer_timeout_ms * 1000000LL;
    loop.status_seq = 0;
    loop.send_failures = 0;
    loop.latency = &latency;
    loop.periods = 0;
    rt_latency_reset(&latency);

    fprintf(stderr, "damperctl-fw: controller %s, %s mode at %d Hz on %s%s\n", opt.controller,
            opt.mode == MODE_LOCKSTEP ? "lockstep" : "realtime", FW_RATE_HZ, opt.lcm_url,
            opt.auth_key_file != NULL ? ", keyed run" : "");
    rc = (opt.mode == MODE_LOCKSTEP) ? run_lockstep(&loop) : run_realtime(&loop);

    publish_status(&loop); /* final status, also after SIGTERM */
    if (opt.mode == MODE_REALTIME && opt.latency_json != NULL &&
        write_latency_json(opt.latency_json, &loop, opt.rt_priority > 0 ? &rt : NULL) != 0) {
        fprintf(stderr, "damperctl-fw: --latency-json: cannot write '%s'\n", opt.latency_json);
        rc = (rc == 0) ? 1 : rc;
    }
    if (app.resent > 0) {
        fprintf(stderr, "damperctl-fw: %ld commands sent again for repeated samples\n", (long)app.resent);
    }
    if (app.rx_forged > 0) {
        fprintf(stderr, "damperctl-fw: %ld SENSORS dropped: their tag did not verify (forged)\n",
                (long)app.rx_forged);
    }
    if (loop.send_failures > 0) {
        fprintf(stderr, "damperctl-fw: %ld LCM publish failures\n", loop.send_failures);
    }
    hal_lcm_close(&hal_lcm);
    return rc;
}
