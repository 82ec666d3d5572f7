/* Discrete state-space controller on fw_gains_t, float32:
 *   v = C x + D y, u = sat(v, u_min, u_max);  then  x = A x + B w,  w = y or [y; u - v] (anti-windup)
 * (output first, so u[k] uses x[k]: no extra period of delay). C x[k+1] is accumulated while
 * x[k+1] is computed (each new state entry is in a register then), so the next step's output
 * only adds D y: the sample-to-command path is nu x ny multiply-adds. A is walked by its row groups
 * (fw_gains.h), two rows at a time where the group has two: one load of each state or input
 * serves both rows (2x2 blocks of a modal form, row pairs of a Schur or dense form).
 * init/test/update in crazyflie-firmware style, with an explicit self. */
#ifndef DAMPERCTL_SS_CONTROLLER_H
#define DAMPERCTL_SS_CONTROLLER_H

#include <stdbool.h>

#include "fw_config.h"
#include "fw_gains.h"

#ifdef __cplusplus
extern "C" {
#endif

/* what follows the leading 2x2 blocks: nothing (one check per step), only the wide row pairs,
 * the wide row pairs (if any) then n_tail1 1x1 blocks, or the wide row pairs (if any) then rows
 * for rows_generic */
enum { SS_REST_NONE = 0, SS_REST_TAIL1 = 1, SS_REST_GENERIC = 2, SS_REST_WIDE = 3 };

struct ss_controller;
typedef bool (*ss_step_fn)(struct ss_controller *self, const float *y, float *u);

typedef struct ss_controller {
    const fw_gains_t *gains;
    ss_step_fn step;     /* the step specialized for (ny, nu), chosen by ss_controller_init */
    float x[FW_MAX_NX];  /* controller state, updated in place (row groups read no row above
                             * their own; a dense A is read from a copy) */
    float cx[FW_MAX_NU]; /* C x[cur], computed with x[cur] at the end of the previous step */
    unsigned
        n_blocks2;    /* leading row groups that are 2x2 diagonal blocks (modal form): fast path */
    unsigned n_wide;  /* then row pairs reading the columns from their own row on (the real Schur
                      * block of an eigenvalue cluster, codegen/realize.py): fast path too */
    unsigned rest;    /* after them: SS_REST_NONE, SS_REST_WIDE, SS_REST_TAIL1 (the last n_tail1
                       * 1x1 blocks of a modal form's real modes: fast path too) or
                       * SS_REST_GENERIC (rows_generic) */
    unsigned n_tail1; /* SS_REST_TAIL1: the 1x1 blocks */
} ss_controller_t;

/* Stores the gains and zeroes the state; reads no matrix, so it is safe on bad gains. */
void ss_controller_init(ss_controller_t *self, const fw_gains_t *gains);

/* true when self->gains passes ss_controller_check_gains(). */
bool ss_controller_test(const ss_controller_t *self);

/* NULL when the gains are usable, else a static string saying why not:
 * dims within FW_MAX_*, every entry finite, u_min < u_max, y_min < y_max, dt > 0. */
const char *ss_controller_check_gains(const fw_gains_t *gains);

/* One step; y has gains->ny entries, u receives gains->nu entries.
 * Returns false when an output or the new state is not finite (the caller must
 * then reset); saturation lets NaN through on purpose so it is detected. */
bool ss_controller_update(ss_controller_t *self, const float *y, float *u);

void ss_controller_reset(ss_controller_t *self);

/* The current state (gains->nx entries). */
const float *ss_controller_state(const ss_controller_t *self);

/* Stored entries of A (by its row groups) and the columns of B (ny, + nu with anti-windup);
 * for gains that passed ss_controller_check_gains. */
unsigned ss_controller_a_len(const fw_gains_t *gains);
unsigned ss_controller_nw(const fw_gains_t *gains);

/* Clamp to [lo, hi]; NaN stays NaN (comparisons with NaN are false). */
float ss_saturate(float v, float lo, float hi);

#ifdef __cplusplus
}
#endif

#endif
