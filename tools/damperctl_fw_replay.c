/* damperctl-fw-replay: golden-log regression of the firmware core, no LCM traffic.
 *
 * Reads an LCM log of a run (damperctl-logger / lcm-logger format), feeds every SENSORS message,
 * in log order, through the firmware's own receive path (hal_lcm_handle_sensor_bytes, the LCM
 * HAL's decoder) into a fresh fw_app_t of the same core and generated designs that damperctl-fw
 * links (damperctl_fw_core, damperctl_fw_gen), and checks each command it produces against the
 * logged COMMANDS message with the same sample_seq.
 *
 * Tolerance: the replay runs the same object code on the same float32 inputs (an LCM float is
 * the IEEE bit pattern, so the decoded sample is bit-identical to what the firmware got), and
 * the core is deterministic, so every command is expected to be bit-identical, and it is
 * (measured: all of them). Integer fields (seq, sample_seq, utime, mode, n_u) must be equal;
 * float fields pass within --tol-ulp float32 ulps (default 4: a build with other flags, e.g.
 * FMA contraction, differs by a rounding or two) or --tol-abs (default 1e-6 N or V, for values
 * around zero, where ulps are meaningless; 1e-6 N is 1e-9 of the actuator range). Any change of
 * a gain, of the controller arithmetic or of the supervisor shows up far above that.
 *
 * Stale logs: RUN_INFO (lcmtypes/run_info_t.lcm) records the digest of the gain coefficients
 * the run used (design_gains_digest, from `damperctl-fw-replay --list`). If the current build's
 * design has another digest, the log cannot be expected to match: exit 3 "stale", regenerate the
 * golden logs (make golden). --perturb-gain alters a copy of the gains after that check (a test
 * device: the replay must then fail with exit 1).
 *
 * usage: damperctl-fw-replay LOG [--controller NAME|passive] [--tol-ulp N] [--tol-abs X]
 *          [--perturb-gain M:i:j:delta|M:i:j:*factor]... [--max-print N] [--no-stale-check] [--quiet]
 *        damperctl-fw-replay --list      (name, input sha256, gains digest, nx ny nu)
 * exit: 0 every command matches, 1 mismatches, 2 usage / unreadable log / nothing to replay,
 *       3 stale log (recorded gains digest differs from the build's)
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "logread.h"

#include "fw_posix.h"

#include "damperctl_msgs_actuator_command_t.h"
#include "damperctl_msgs_controller_status_t.h"
#include "damperctl_msgs_run_info_t.h"
#include "fw_app.h"
#include "fw_gains.h"
#include "hal_lcm.h"

#define EXIT_MISMATCH 1
#define EXIT_USAGE 2
#define EXIT_STALE 3
#define MAX_PERTURB 16

typedef struct {
    char matrix;   /* 'A' 'B' 'C' 'D' */
    int row, col;
    float delta;   /* added to the entry, or */
    bool scale;    /* true: the entry is multiplied by delta */
} perturb_t;

typedef struct {
    const char *log_path;
    const char *controller;   /* NULL: from RUN_INFO */
    long tol_ulp;
    double tol_abs;
    perturb_t perturb[MAX_PERTURB];
    int n_perturb;
    long max_print;
    bool stale_check, quiet, list;
} options_t;

typedef struct {
    uint8_t *data;
    int len;
    bool preview; /* a ROAD_PREVIEW frame (in log order among the SENSORS), not a sample */
} bytes_t;

typedef struct {
    damperctl_msgs_actuator_command_t msg;
    bytes_t raw;
    long index;   /* position among the logged commands */
    bool used;
} logged_cmd_t;

typedef struct {
    bool present;
    char scenario[128], road_id[128], case_id[128], controller[128], mode[32];
    char design_input_sha256[80], design_gains_digest[40];
    int64_t expected_samples;
} run_info_t;

static fw_app_t app;
static hal_lcm_t hal_lcm;

/* ---- gains digest: FNV-1a 64 over the coefficients (IEEE bits, little-endian order) ---- */

static uint64_t fnv_bytes(uint64_t h, const uint8_t *p, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++) {
        h ^= p[i];
        h *= 1099511628211ULL;
    }
    return h;
}

static uint64_t fnv_u8(uint64_t h, unsigned v)
{
    const uint8_t b = (uint8_t)v;
    return fnv_bytes(h, &b, 1);
}

static uint64_t fnv_floats(uint64_t h, const float *v, size_t n)
{
    size_t i;
    if (v == NULL) {
        return fnv_u8(fnv_u8(h, 0xA5u), 0x5Au);   /* "no array" marker */
    }
    for (i = 0; i < n; i++) {
        uint32_t bits;
        uint8_t le[4];
        memcpy(&bits, &v[i], sizeof bits);
        le[0] = (uint8_t)bits;
        le[1] = (uint8_t)(bits >> 8);
        le[2] = (uint8_t)(bits >> 16);
        le[3] = (uint8_t)(bits >> 24);
        h = fnv_bytes(h, le, 4);
    }
    return h;
}

static uint64_t gains_digest(const fw_gains_t *g)
{
    uint64_t h = 14695981039346656037ULL;
    const size_t nx = g->nx, ny = g->ny, nu = g->nu;
    size_t i;
    h = fnv_u8(fnv_u8(fnv_u8(fnv_u8(h, g->nx), g->ny), g->nu), g->output_kind);
    h = fnv_floats(h, &g->dt, 1);
    h = fnv_u8(h, g->anti_windup);
    h = fnv_u8(h, g->n_groups);
    for (i = 0; g->groups != NULL && i < g->n_groups; i++) {
        h = fnv_u8(fnv_u8(fnv_u8(h, g->groups[i].rows), g->groups[i].col0), g->groups[i].ncol);
    }
    h = fnv_floats(h, g->A, g->nx ? ss_controller_a_len(g) : 0u);
    h = fnv_floats(h, g->B, nx * ss_controller_nw(g));
    h = fnv_floats(h, g->C, nu * nx);
    h = fnv_floats(h, g->D, nu * ny);
    h = fnv_floats(h, g->u_min, nu);
    h = fnv_floats(h, g->u_max, nu);
    h = fnv_floats(h, g->y_min, ny);
    h = fnv_floats(h, g->y_max, ny);
    h = fnv_floats(h, &g->v_max, 1);
    if (g->force_y_index == NULL) {
        h = fnv_u8(h, 0xFFu);
    } else {
        for (i = 0; i < nu; i++) {
            h = fnv_u8(h, (unsigned)(uint8_t)g->force_y_index[i]);
        }
    }
    return h;
}

static void digest_hex(const fw_gains_t *g, char out[17])
{
    snprintf(out, 17, "%016" PRIx64, gains_digest(g));
}

/* ---- perturbed copy of a design ---- */

static fw_gains_t perturbed;
static float pA[FW_MAX_NX * FW_MAX_NX], pB[FW_MAX_NX * (FW_MAX_NY + FW_MAX_NU)], pC[FW_MAX_NU * FW_MAX_NX],
    pD[FW_MAX_NU * FW_MAX_NY];

static const fw_gains_t *perturb_gains(const fw_gains_t *g, const options_t *opt)
{
    int k;
    const unsigned a_len = ss_controller_a_len(g), nw = ss_controller_nw(g);
    perturbed = *g;
    if (g->A) { memcpy(pA, g->A, sizeof(float) * a_len); perturbed.A = pA; }
    if (g->B) { memcpy(pB, g->B, sizeof(float) * g->nx * nw); perturbed.B = pB; }
    if (g->C) { memcpy(pC, g->C, sizeof(float) * g->nu * g->nx); perturbed.C = pC; }
    if (g->D) { memcpy(pD, g->D, sizeof(float) * g->nu * g->ny); perturbed.D = pD; }
    for (k = 0; k < opt->n_perturb; k++) {
        const perturb_t *p = &opt->perturb[k];
        int rows = 0, cols = 0;
        float *m = NULL;
        switch (p->matrix) {
        /* a structured A (row groups) is addressed as one row of its stored entries */
        case 'A': rows = g->groups ? 1 : g->nx; cols = g->groups ? (int)a_len : g->nx; m = g->A ? pA : NULL; break;
        case 'B': rows = g->nx; cols = (int)nw; m = g->B ? pB : NULL; break;
        case 'C': rows = g->nu; cols = g->nx; m = g->C ? pC : NULL; break;
        default:  rows = g->nu; cols = g->ny; m = g->D ? pD : NULL; break;
        }
        if (m == NULL || p->row < 0 || p->row >= rows || p->col < 0 || p->col >= cols) {
            fprintf(stderr, "damperctl-fw-replay: --perturb-gain %c:%d:%d: outside %s's %c (%dx%d)\n",
                    p->matrix, p->row, p->col, g->name, p->matrix, rows, cols);
            return NULL;
        }
        {
            float *e = &m[p->row * cols + p->col];
            const float v = p->scale ? *e * p->delta : *e + p->delta;
            fprintf(stderr, "damperctl-fw-replay: perturbed %s %c[%d][%d]: %.9g -> %.9g\n", g->name, p->matrix,
                    p->row, p->col, (double)*e, (double)v);
            if (v == *e) {
                fprintf(stderr, "damperctl-fw-replay: warning: %c[%d][%d] %s %g is below its float32 resolution: "
                        "the gain does not change\n", p->matrix, p->row, p->col, p->scale ? "*" : "+",
                        (double)p->delta);
            }
            *e = v;
        }
    }
    return &perturbed;
}

/* ---- options ---- */

static void usage(FILE *f)
{
    fprintf(f,
            "usage: damperctl-fw-replay LOG [--controller NAME|passive] [--tol-ulp N] [--tol-abs X]\n"
            "         [--perturb-gain M:i:j:delta|M:i:j:*factor]... [--max-print N] [--no-stale-check] [--quiet]\n"
            "       damperctl-fw-replay --list\n"
            "  feeds the log's SENSORS to the firmware core and checks every command against COMMANDS\n"
            "  --controller     design (default: RUN_INFO.controller of the log)\n"
            "  --tol-ulp N      float32 ulps allowed per force/voltage (default 4)\n"
            "  --tol-abs X      or this absolute difference [N, V] (default 1e-6)\n"
            "  --perturb-gain   M:i:j:delta adds delta to entry (i, j) of matrix M (A, B, C or D) of a copy\n"
            "                   of the gains; M:i:j:*factor multiplies it\n"
            "  --no-stale-check replay even if RUN_INFO's gains digest differs from the build's\n"
            "  --list           designs: name, input sha256, gains digest, nx ny nu\n"
            "exit: 0 match, 1 mismatches, 2 usage / bad log, 3 stale log (regenerate: make golden)\n");
}

static int usage_error(const char *what, const char *value)
{
    fprintf(stderr, "damperctl-fw-replay: %s%s%s%s\ntry damperctl-fw-replay --help\n", what,
            value ? " '" : "", value ? value : "", value ? "'" : "");
    return EXIT_USAGE;
}

static int parse_options(int argc, char **argv, options_t *o)
{
    int i;
    memset(o, 0, sizeof *o);
    o->tol_ulp = 4;
    o->tol_abs = 1e-6;
    o->max_print = 10;
    o->stale_check = true;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        const bool has_value = i + 1 < argc;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return 0;
        } else if (strcmp(a, "--list") == 0) {
            o->list = true;
        } else if (strcmp(a, "--quiet") == 0) {
            o->quiet = true;
        } else if (strcmp(a, "--no-stale-check") == 0) {
            o->stale_check = false;
        } else if (strcmp(a, "--controller") == 0 && has_value) {
            o->controller = argv[++i];
        } else if (strcmp(a, "--tol-ulp") == 0 && has_value) {
            char *end;
            o->tol_ulp = strtol(argv[++i], &end, 10);
            if (*end != '\0' || o->tol_ulp < 0) return usage_error("--tol-ulp: expected an integer >= 0, got", argv[i]);
        } else if (strcmp(a, "--tol-abs") == 0 && has_value) {
            char *end;
            o->tol_abs = strtod(argv[++i], &end);
            if (*end != '\0' || !(o->tol_abs >= 0.0)) return usage_error("--tol-abs: expected a number >= 0, got", argv[i]);
        } else if (strcmp(a, "--max-print") == 0 && has_value) {
            o->max_print = strtol(argv[++i], NULL, 10);
        } else if (strcmp(a, "--perturb-gain") == 0 && has_value) {
            perturb_t p;
            char m;
            int used = 0;
            float d;
            if (o->n_perturb >= MAX_PERTURB) return usage_error("--perturb-gain: too many", NULL);
            char buf[64];
            const char *spec = argv[++i];
            const char *last = strrchr(spec, ':');
            p.scale = last != NULL && last[1] == '*';
            if (p.scale) {   /* M:i:j:*factor -> parse "M:i:j:factor" */
                snprintf(buf, sizeof buf, "%.*s:%s", (int)(last - spec), spec, last + 2);
                spec = buf;
            }
            if (sscanf(spec, "%c:%d:%d:%f%n", &m, &p.row, &p.col, &d, &used) != 4 || spec[used] != '\0' ||
                strchr("ABCD", m) == NULL || m == '\0') {
                return usage_error("--perturb-gain: expected M:i:j:delta or M:i:j:*factor (M: A, B, C or D), got",
                                   argv[i]);
            }
            p.matrix = m;
            p.delta = d;
            o->perturb[o->n_perturb++] = p;
        } else if (a[0] == '-') {
            return usage_error(has_value ? "unknown option" : "unknown option or missing value", a);
        } else if (o->log_path == NULL) {
            o->log_path = a;
        } else {
            return usage_error("one log only, got also", a);
        }
    }
    if (!o->list && o->log_path == NULL) {
        return usage_error("missing LOG", NULL);
    }
    return -1;
}

/* ---- float comparison ---- */

static int64_t ordered(float f)
{
    int32_t i;
    memcpy(&i, &f, sizeof i);
    return i < 0 ? (int64_t)INT32_MIN - (int64_t)i : (int64_t)i;
}

static int64_t ulp_distance(float a, float b)
{
    if (isnan(a) || isnan(b)) {
        return (isnan(a) && isnan(b)) ? 0 : INT64_MAX;
    }
    return llabs(ordered(a) - ordered(b));
}

/* ---- reading the log ---- */

/* The big-endian int64 at offset off of an encoded message (utime after the fingerprint); 0 when
 * the message is shorter. */
static int64_t be_i64(const uint8_t *d, int len, int off)
{
    uint64_t v = 0;
    int k;
    if (len < off + 8) return 0;
    for (k = 0; k < 8; k++) v = (v << 8) | d[off + k];
    return (int64_t)v;
}

static bool copy_bytes(bytes_t *b, const void *p, int32_t n)
{
    b->data = malloc(n > 0 ? (size_t)n : 1u);
    if (b->data == NULL) {
        fprintf(stderr, "damperctl-fw-replay: out of memory\n");
        return false;
    }
    if (n > 0) memcpy(b->data, p, (size_t)n);
    b->len = n;
    return true;
}

/* Grows *arr (elements of size `size`) to hold one more; false (and *arr untouched) when out of memory. */
static bool grow(void **arr, long *cap, long n, size_t size)
{
    void *bigger;
    long want;
    if (n < *cap) return true;
    want = *cap ? 2 * *cap : 4096;
    bigger = realloc(*arr, (size_t)want * size);
    if (bigger == NULL) {
        fprintf(stderr, "damperctl-fw-replay: out of memory\n");
        return false;
    }
    *arr = bigger;
    *cap = want;
    return true;
}

/* LCM 1.5's string decoder checks neither a negative length nor the terminating NUL (it
 * over-reads the heap on a string without one), so a message with strings is walked first.
 * layout: one letter per field after the 8-byte fingerprint, q/d 8 bytes, i 4, b 1, s a string
 * (int32 big-endian length including the NUL, then the bytes, the last one NUL). Returns the
 * encoded length the fields take, or -1 if a string is invalid or anything runs past len. */
static int32_t walk_layout(const uint8_t *data, int32_t len, const char *layout)
{
    int32_t pos = 8;
    const char *f;
    if (data == NULL || len < 8) return -1;
    for (f = layout; *f; f++) {
        int32_t n;
        switch (*f) {
        case 'q': case 'd': n = 8; break;
        case 'i': n = 4; break;
        case 'b': n = 1; break;
        case 's': {
            uint32_t u;
            if (len - pos < 4) return -1;
            u = ((uint32_t)data[pos] << 24) | ((uint32_t)data[pos + 1] << 16) | ((uint32_t)data[pos + 2] << 8) |
                (uint32_t)data[pos + 3];
            pos += 4;
            if (u < 1u || u > (uint32_t)(len - pos)) return -1;   /* negative, empty or oversized */
            n = (int32_t)u;
            if (data[pos + n - 1] != '\0') return -1;             /* no terminating NUL */
            break;
        }
        default: return -1;
        }
        if (len - pos < n) return -1;
        pos += n;
    }
    return pos;
}

/* Field layouts of the types with strings (lcmtypes/run_info_t.lcm, controller_status_t.lcm). */
#define RUN_INFO_LAYOUT "qsssississssssssdiqssi"
#define STATUS_LAYOUT "qqbisqqiiiiiiiiq"

static void copy_str(char *dst, size_t n, const char *src)
{
    snprintf(dst, n, "%s", src != NULL ? src : "");
}

static int cmp_cmd(const void *a, const void *b)
{
    const logged_cmd_t *x = a, *y = b;
    if (x->msg.sample_seq != y->msg.sample_seq) return x->msg.sample_seq < y->msg.sample_seq ? -1 : 1;
    return x->index < y->index ? -1 : (x->index > y->index);
}

static logged_cmd_t *find_cmd(logged_cmd_t *cmds, long n, int64_t sample_seq)
{
    long lo = 0, hi = n;   /* first with sample_seq >= wanted, not yet used */
    while (lo < hi) {
        const long mid = lo + (hi - lo) / 2;
        if (cmds[mid].msg.sample_seq < sample_seq) lo = mid + 1; else hi = mid;
    }
    for (; lo < n && cmds[lo].msg.sample_seq == sample_seq; lo++) {
        if (!cmds[lo].used) return &cmds[lo];
    }
    return NULL;
}

/* What the replay takes from a log, event by event (collect_event: also the fuzz entry point,
 * tests/fuzz/fuzz_fw_replay.c). */
typedef struct {
    bytes_t *sensors;
    logged_cmd_t *cmds;
    long n_sensors, cap_sensors, n_cmds, cap_cmds, n_status, n_other, n_periods, undecodable;
    damperctl_msgs_controller_status_t last_status;
    bool have_status;
    run_info_t ri;
} collected_t;

static void collect_init(collected_t *c)
{
    memset(c, 0, sizeof *c);
}

static void collect_free(collected_t *c)
{
    long i;
    if (c->have_status) damperctl_msgs_controller_status_t_decode_cleanup(&c->last_status);
    for (i = 0; i < c->n_sensors; i++) free(c->sensors[i].data);
    for (i = 0; i < c->n_cmds; i++) free(c->cmds[i].raw.data);
    free(c->sensors);
    free(c->cmds);
    collect_init(c);
}

/* One log event. Undecodable COMMANDS, RUN_INFO and CONTROLLER_STATUS are counted in
 * c->undecodable (and named on stderr unless quiet). Returns false only when out of memory. */
static bool collect_event(collected_t *c, const char *path, int64_t eventnum, const char *channel,
                          const uint8_t *data, int32_t len, bool quiet)
{
    if (channel == NULL || data == NULL || len < 0) {
        c->undecodable++;
        return true;
    }
    if (strcmp(channel, "SENSORS") == 0 || strcmp(channel, "ROAD_PREVIEW") == 0) {
        /* the road preview frames stay in order with the samples: the firmware gets each frame
         * before the sample of its period (docs/INTERFACES.md "Road preview") */
        if (!grow((void **)&c->sensors, &c->cap_sensors, c->n_sensors, sizeof *c->sensors) ||
            !copy_bytes(&c->sensors[c->n_sensors], data, len)) {
            return false;
        }
        c->sensors[c->n_sensors].preview = strcmp(channel, "ROAD_PREVIEW") == 0;
        c->n_sensors++;
    } else if (strcmp(channel, "COMMANDS") == 0) {
        logged_cmd_t cmd;
        memset(&cmd, 0, sizeof cmd);
        if (damperctl_msgs_actuator_command_t_decode(data, 0, len, &cmd.msg) < 0) {
            if (!quiet) {
                fprintf(stderr, "damperctl-fw-replay: %s: undecodable COMMANDS event %" PRId64 "\n", path, eventnum);
            }
            c->undecodable++;
            return true;
        }
        if (!grow((void **)&c->cmds, &c->cap_cmds, c->n_cmds, sizeof *c->cmds) ||
            !copy_bytes(&cmd.raw, data, len)) {
            return false;
        }
        cmd.index = c->n_cmds;
        c->cmds[c->n_cmds++] = cmd;
    } else if (strcmp(channel, "RUN_INFO") == 0) {
        damperctl_msgs_run_info_t m;
        const int32_t n = walk_layout(data, len, RUN_INFO_LAYOUT);
        if (c->ri.present) return true;
        if (n < 0 || damperctl_msgs_run_info_t_decode(data, 0, n, &m) != n) {
            if (!quiet) fprintf(stderr, "damperctl-fw-replay: %s: undecodable RUN_INFO event %" PRId64 " (ignored)\n",
                                path, eventnum);
            c->undecodable++;
            return true;
        }
        c->ri.present = true;
        copy_str(c->ri.scenario, sizeof c->ri.scenario, m.scenario);
        copy_str(c->ri.road_id, sizeof c->ri.road_id, m.road_id);
        copy_str(c->ri.case_id, sizeof c->ri.case_id, m.case_id);
        copy_str(c->ri.controller, sizeof c->ri.controller, m.controller);
        copy_str(c->ri.mode, sizeof c->ri.mode, m.mode);
        copy_str(c->ri.design_input_sha256, sizeof c->ri.design_input_sha256, m.design_input_sha256);
        copy_str(c->ri.design_gains_digest, sizeof c->ri.design_gains_digest, m.design_gains_digest);
        c->ri.expected_samples = m.expected_samples;
        damperctl_msgs_run_info_t_decode_cleanup(&m);
    } else if (strcmp(channel, "CONTROLLER_STATUS") == 0) {
        damperctl_msgs_controller_status_t st;
        const int32_t n = walk_layout(data, len, STATUS_LAYOUT);
        c->n_status++;
        if (n < 0 || damperctl_msgs_controller_status_t_decode(data, 0, n, &st) != n) {
            c->undecodable++;
            return true;
        }
        if (c->have_status) damperctl_msgs_controller_status_t_decode_cleanup(&c->last_status);
        c->last_status = st;
        c->have_status = true;
    } else if (strcmp(channel, "PERIODS") == 0) {
        c->n_periods++; /* period_block_t: a block log, read expanded (damperctl replay) */
    } else {
        c->n_other++;
    }
    return true;
}

/* Replays the collected SENSORS through the core and compares with the collected COMMANDS.
 * Returns the exit code. */
static int replay(const options_t *optp, collected_t *c)
{
    const options_t opt = *optp;
    run_info_t ri = c->ri;
    bytes_t *sensors = c->sensors;
    logged_cmd_t *cmds = c->cmds;
    const long n_sensors = c->n_sensors, n_cmds = c->n_cmds;
    long n_previews = 0, next_preview = 0; /* ROAD_PREVIEW frames among them, the next to deliver */
    const damperctl_msgs_controller_status_t last_status = c->last_status;
    const bool have_status = c->have_status;
    const char *controller;
    const fw_gains_t *gains = NULL;
    char digest_now[17] = "";
    long i, accepted = 0, compared = 0, bit_identical = 0, within_tol = 0, mismatches = c->undecodable;
    long undelivered = 0, not_logged = 0, not_replayed = 0, printed = 0;
    double max_df = 0.0, max_dv = 0.0;
    int64_t max_ulp = 0;
    /* which controller, and is the log about the gains this build has? */
    controller = opt.controller ? opt.controller : (ri.present ? ri.controller : NULL);
    if (controller == NULL || controller[0] == '\0') {
        fprintf(stderr, "damperctl-fw-replay: %s has no RUN_INFO: give --controller NAME|passive\n", opt.log_path);
        return EXIT_USAGE;
    }
    if (ri.present && strcmp(ri.mode, "lockstep") != 0) {
        fprintf(stderr, "damperctl-fw-replay: %s is a %s run: only lockstep runs replay exactly (in real time the\n"
                "firmware steps on the latest sample of its own clock period and trips on missed periods)\n",
                opt.log_path, ri.mode);
        return EXIT_USAGE;
    }
    if (strcmp(controller, "passive") != 0) {
        gains = fw_posix_find_design(controller);
        if (gains == NULL) {
            fprintf(stderr, "damperctl-fw-replay: controller '%s' is not in this firmware build (fw_designs[]; "
                    "--list)%s\n", controller, ri.present ? ": the golden log is stale, regenerate it (make golden)" : "");
            return ri.present ? EXIT_STALE : EXIT_USAGE;
        }
        digest_hex(gains, digest_now);
    }
    if (!opt.quiet) {
        if (ri.present) {
            printf("replay %s: scenario %s, road %s, case %s, controller %s (%s)\n", opt.log_path, ri.scenario,
                   ri.road_id, ri.case_id, controller, opt.controller ? "--controller" : "RUN_INFO");
        } else {
            printf("replay %s: no RUN_INFO, controller %s (--controller)\n", opt.log_path, controller);
        }
    }
    if (gains != NULL && opt.stale_check) {
        const bool same_controller = ri.present && strcmp(controller, ri.controller) == 0;
        if (!ri.present || !same_controller) {
            fprintf(stderr, "damperctl-fw-replay: warning: %s; not checking that the log's gains are the build's\n",
                    !ri.present ? "no RUN_INFO in the log" : "--controller differs from RUN_INFO's");
        } else if (ri.design_gains_digest[0] == '\0') {
            fprintf(stderr, "damperctl-fw-replay: %s records no gains digest for %s: cannot tell whether it is "
                    "current; regenerate it (make golden) or pass --no-stale-check\n", opt.log_path, controller);
            return EXIT_STALE;
        } else if (strcmp(ri.design_gains_digest, digest_now) != 0) {
            fprintf(stderr, "damperctl-fw-replay: STALE: %s was recorded with gains digest %s of design %s "
                    "(input sha256 %.12s), the current build has %s (input sha256 %.12s): the design changed "
                    "since the log was made; regenerate the golden logs: make golden\n", opt.log_path,
                    ri.design_gains_digest, controller, ri.design_input_sha256, digest_now,
                    gains->input_hash ? gains->input_hash : "-");
            return EXIT_STALE;
        }
    }
    if (gains != NULL && opt.n_perturb > 0) {
        gains = perturb_gains(gains, &opt);
        if (gains == NULL) return EXIT_USAGE;
    } else if (gains == NULL && opt.n_perturb > 0) {
        return usage_error("--perturb-gain: the passive controller has no gains", NULL);
    }
    if (fw_app_check_gains(gains) != NULL || !fw_app_init(&app, gains)) {
        fprintf(stderr, "damperctl-fw-replay: design '%s' rejected by the core: %s\n", controller,
                fw_app_check_gains(gains) ? fw_app_check_gains(gains) : "invalid");
        return EXIT_USAGE;
    }
    if (gains != NULL && fw_app_set_preview(&app, fw_posix_find_preview(controller)) != NULL) {
        fprintf(stderr, "damperctl-fw-replay: design '%s': road preview rejected by the core\n", controller);
        return EXIT_USAGE;
    }
    if (n_sensors == 0 && c->n_periods > 0) {
        fprintf(stderr, "damperctl-fw-replay: %s stores its periods in %ld PERIODS blocks (a simulator-written run "
                "log): replay it with `damperctl replay`, which expands them\n", opt.log_path, c->n_periods);
        return EXIT_USAGE;
    }
    if (n_sensors == 0) {
        fprintf(stderr, "damperctl-fw-replay: %s holds no SENSORS message: nothing to replay\n", opt.log_path);
        return EXIT_USAGE;
    }
    hal_lcm_init(&hal_lcm, &app);
    {
        hal_t hal = hal_lcm_hal(&hal_lcm);
        if (n_cmds > 0) qsort(cmds, (size_t)n_cmds, sizeof *cmds, cmp_cmd);
        for (i = 0; i < n_sensors; i++) {
            fw_sample_t s;
            fw_command_t cmd;
            logged_cmd_t *lc;
            int k, len;
            bool bad = false;

            if (sensors[i].preview) {
                continue; /* delivered by time below */
            }
            /* every ROAD_PREVIEW frame published at or before this sample's time first (a
             * simulator log writes its frames ahead of the PERIODS block holding the samples) */
            {
                const int64_t t_sample = be_i64(sensors[i].data, sensors[i].len, 8);
                for (; next_preview < n_sensors; next_preview++) {
                    const bytes_t *f = &sensors[next_preview];
                    if (!f->preview) {
                        continue;
                    }
                    if (be_i64(f->data, f->len, 8) > t_sample) {
                        break;
                    }
                    (void)hal_lcm_handle_preview_bytes(&hal_lcm, f->data, (size_t)f->len);
                    n_previews++;
                }
            }
            if (hal_lcm_handle_sensor_bytes(&hal_lcm, sensors[i].data, (size_t)sensors[i].len) != HAL_LCM_RX_DELIVERED ||
                hal.receive(hal.ctx, &s, 0) != HAL_RX_SAMPLE) {
                undelivered++;   /* the firmware's HAL would have dropped it too */
                continue;
            }
            if (!fw_app_on_sample(&app, &s, &cmd)) {
                continue;        /* duplicate / out of order: no command, as in the firmware */
            }
            accepted++;
            lc = find_cmd(cmds, n_cmds, cmd.sample_seq);
            if (lc == NULL) {
                not_logged++;
                mismatches++;
                if (printed++ < opt.max_print) {
                    printf("  MISMATCH sample %" PRId64 ": the replay commands %.9g N / %.9g V, the log has no command\n",
                           cmd.sample_seq, (double)cmd.force[0], (double)cmd.voltage[0]);
                }
                continue;
            }
            lc->used = true;
            compared++;
            len = hal_lcm_encode_command(&hal_lcm, &cmd);
            /* the bytes before auth_tag: the replay has no run key (a keyed run's logged commands
             * carry tags; those of PERIODS blocks 0) */
            if (len == lc->raw.len && len >= RUN_AUTH_TAG_BYTES &&
                memcmp(hal_lcm.tx_buf, lc->raw.data, (size_t)(len - RUN_AUTH_TAG_BYTES)) == 0) {
                bit_identical++;
                continue;
            }
            bad = cmd.seq != lc->msg.seq || cmd.utime != lc->msg.utime || cmd.mode != lc->msg.mode ||
                  cmd.n_u != lc->msg.n_u;
            for (k = 0; k < FW_MAX_NU; k++) {
                const float r[2] = {cmd.force[k], cmd.voltage[k]};
                const float l[2] = {lc->msg.force[k], lc->msg.voltage[k]};
                int j;
                for (j = 0; j < 2; j++) {
                    const double d = fabs((double)r[j] - (double)l[j]);
                    const int64_t u = ulp_distance(r[j], l[j]);
                    if (j == 0 && d > max_df) max_df = d;
                    if (j == 1 && d > max_dv) max_dv = d;
                    if (u > max_ulp && !(d <= opt.tol_abs)) max_ulp = u;
                    if (!(u <= opt.tol_ulp || d <= opt.tol_abs)) bad = true;
                }
            }
            if (bad) {
                mismatches++;
                if (printed++ < opt.max_print) {
                    printf("  MISMATCH sample %" PRId64 " (t %.3f s): replay seq %" PRId64 " mode %d force %.9g "
                           "voltage %.9g | log seq %" PRId64 " mode %d force %.9g voltage %.9g (%" PRId64 " ulp)\n",
                           cmd.sample_seq, (double)cmd.utime * 1e-6, cmd.seq, cmd.mode, (double)cmd.force[0],
                           (double)cmd.voltage[0], lc->msg.seq, lc->msg.mode, (double)lc->msg.force[0],
                           (double)lc->msg.voltage[0], ulp_distance(cmd.force[0], lc->msg.force[0]));
                }
            } else {
                within_tol++;
            }
        }
    }
    for (i = 0; i < n_cmds; i++) {
        if (!cmds[i].used) {
            not_replayed++;
            mismatches++;
            if (printed++ < opt.max_print) {
                printf("  MISMATCH logged command seq %" PRId64 " for sample %" PRId64 ": the replay made none\n",
                       cmds[i].msg.seq, cmds[i].msg.sample_seq);
            }
        }
    }
    if (printed > opt.max_print) {
        printf("  ... %ld more mismatches not shown (--max-print)\n", printed - opt.max_print);
    }
    if (!opt.quiet || mismatches > 0) {
        printf("  samples %ld", n_sensors - n_previews);
        if (ri.present) printf(" (RUN_INFO expects %" PRId64 ")", ri.expected_samples);
        printf(", accepted %ld, logged commands %ld, compared %ld: %ld bit-identical, %ld within tolerance, "
               "%ld mismatches", accepted, n_cmds, compared, bit_identical, within_tol, mismatches);
        if (not_logged || not_replayed || undelivered) {
            printf(" (%ld replayed commands not in the log, %ld logged commands not replayed, %ld samples the HAL "
                   "rejects)", not_logged, not_replayed, undelivered);
        }
        if (c->undecodable) printf(" (%ld undecodable messages)", c->undecodable);
        printf("\n  max |d force| %.3g N, max |d voltage| %.3g V, max %" PRId64 " ulp; tolerance %ld ulp or %.3g "
               "absolute%s\n", max_df, max_dv, max_ulp, opt.tol_ulp, opt.tol_abs,
               opt.n_perturb ? "; gains PERTURBED (--perturb-gain)" : "");
        if (have_status) {
            printf("  firmware's last status: steps %" PRId64 ", faults %d, rx_duplicate %d; replay: steps %" PRId64
                   ", faults %d, rx_duplicate %d\n", last_status.steps, last_status.faults,
                   last_status.rx_duplicate, app.steps, app.supervisor.faults, app.rx_duplicate);
        }
        printf("%s\n", mismatches == 0 ? "PASS" : "FAIL");
    }
    return mismatches == 0 ? 0 : EXIT_MISMATCH;
}

/* ---- reading the log: never liblcm's reader (it trusts the event lengths), the checked one ---- */

typedef struct {
    collected_t *col;
    const char *path;
    bool quiet, failed;
} walk_ctx_t;

static int on_event(void *ctx, const dc_event_t *ev)
{
    walk_ctx_t *w = ctx;
    if (!collect_event(w->col, w->path, ev->eventnum, ev->channel, ev->data, ev->len, w->quiet)) {
        w->failed = true;
        return 1;
    }
    return 0;
}

/* Reads and checks the log (tools/logfmt/logread.c: the rules of damperctl check-log) into col.
 * Returns -1 when the log is whole (replay it), else the exit code: 2 not a readable log or a
 * block log, 1 a damaged or partial log (a replay of part of a run cannot pass). */
static int check_buffer(const options_t *opt, collected_t *col, const uint8_t *buf, size_t n)
{
    dc_check_t chk;
    walk_ctx_t w;
    long problems;
    w.col = col;
    w.path = opt->log_path;
    w.quiet = true;
    w.failed = false;
    dc_check_init(&chk);
    problems = dc_log_check(&chk, buf, n, on_event, &w);
    if (w.failed) {
        dc_check_free(&chk);
        return EXIT_USAGE;
    }
    if (chk.periods > 0 && col->n_sensors == 0) {
        fprintf(stderr, "damperctl-fw-replay: %s stores its periods in %ld PERIODS blocks (a simulator-written run "
                "log): replay it with `damperctl replay`, which expands them\n", opt->log_path, chk.periods);
        dc_check_free(&chk);
        return EXIT_USAGE;
    }
    if (problems > 0) {
        printf("%s: the log is damaged or partial (%ld problems):\n%s", opt->log_path, problems, chk.text);
        printf("FAIL\n");
        dc_check_free(&chk);
        return EXIT_MISMATCH;
    }
    dc_check_free(&chk);
    return -1;
}

static int read_and_check(const options_t *opt, collected_t *col)
{
    uint8_t *buf;
    size_t n;
    char err[512];
    int rc;
    if (dc_log_read_file(opt->log_path, &buf, &n, err, sizeof err) != 0) {
        fprintf(stderr, "damperctl-fw-replay: %s\n", err);
        return EXIT_USAGE;
    }
    rc = check_buffer(opt, col, buf, n);
    free(buf);
    return rc;
}

#ifndef DAMPERCTL_FW_REPLAY_NO_MAIN
int main(int argc, char **argv)
{
    options_t opt;
    collected_t col;
    int rc = parse_options(argc, argv, &opt);

    if (rc >= 0) return rc;
    if (opt.list) {
        unsigned k;
        for (k = 0; k < fw_n_designs; k++) {
            char d[17];
            digest_hex(fw_designs[k], d);
            printf("%s %s %s %u %u %u\n", fw_designs[k]->name,
                   fw_designs[k]->input_hash ? fw_designs[k]->input_hash : "-", d,
                   (unsigned)fw_designs[k]->nx, (unsigned)fw_designs[k]->ny, (unsigned)fw_designs[k]->nu);
        }
        return 0;
    }

    collect_init(&col);
    rc = read_and_check(&opt, &col);
    if (rc < 0) rc = replay(&opt, &col);
    collect_free(&col);
    return rc;
}
#endif
