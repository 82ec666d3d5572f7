#include "fw_app.h"

#include <stddef.h>
#include <string.h>

static int32_t saturating_inc(int32_t v)
{
    return (v < INT32_MAX) ? v + 1 : v;
}

const char *fw_app_check_gains(const fw_gains_t *gains)
{
    return controller_check(controller_type_for(gains), gains);
}

bool fw_app_init(fw_app_t *self, const fw_gains_t *gains)
{
    const bool valid = (fw_app_check_gains(gains) == NULL);
    self->gains = valid ? gains : NULL; /* rejected gains: stay safe, run passive */
    controller_init(&self->controller, controller_type_for(self->gains), self->gains);
    supervisor_init(&self->supervisor);
    self->has_sample = false;
    self->last_sample_seq = -1;
    self->next_command_seq = 0;
    self->steps = 0;
    self->rx_malformed = self->rx_oversized = 0;
    self->rx_duplicate = self->rx_out_of_order = 0;
    self->rx_forged = 0;
    self->deadline_overruns = 0;
    self->step_time_max_ns = 0;
    self->transition_pending = false;
    self->has_command = false;
    memset(&self->last_command, 0, sizeof(self->last_command));
    self->resent = 0;
    fw_preview_init(&self->preview, NULL);
    return valid;
}

const char *fw_app_set_preview(fw_app_t *self, const fw_preview_gains_t *preview)
{
    const char *why = NULL;
    if (preview != NULL && self->gains == NULL) {
        why = "preview: no feedback design to add it to";
    } else if (preview != NULL && self->gains->output_kind != FW_OUTPUT_FORCE) {
        why = "preview: the design's output is not an actuator force";
    } else if (preview != NULL) {
        why = fw_preview_check(preview, self->gains->nu, self->gains->ny);
    }
    fw_preview_init(&self->preview, why == NULL ? preview : NULL);
    return why;
}

void fw_app_on_preview(fw_app_t *self, const fw_preview_frame_t *frame)
{
    (void)fw_preview_on_frame(&self->preview, frame);
}

fw_state_t fw_app_state(const fw_app_t *self)
{
    if (!self->has_sample) {
        return FW_STATE_INIT;
    }
    if (self->gains == NULL) {
        return FW_STATE_PASSIVE;
    }
    return self->supervisor.state;
}

bool fw_app_take_transition(fw_app_t *self)
{
    const bool pending = self->transition_pending;
    self->transition_pending = false;
    return pending;
}

static void fill_command(fw_app_t *self, int64_t utime, fw_mode_t mode,
                         const controller_output_t *out, fw_command_t *cmd)
{
    unsigned i;
    cmd->utime = utime;
    cmd->seq = self->next_command_seq++;
    cmd->sample_seq = self->last_sample_seq;
    cmd->mode = (int8_t)mode;
    cmd->n_u = (int8_t)out->n_u;
    for (i = 0; i < FW_MAX_NU; i++) {
        cmd->force[i] = out->force[i];
        cmd->voltage[i] = out->voltage[i];
    }
    self->last_command = *cmd;
    self->has_command = true;
}

/* Output of the configured design for one good or bad sample (gains != NULL). */
static fw_mode_t supervised_step(fw_app_t *self, const fw_sample_t *sample,
                                 controller_output_t *out)
{
    const int32_t bits = supervisor_check_sample(self->gains, sample->n_y, sample->y);
    const supervisor_action_t action = supervisor_on_sample(&self->supervisor, bits);

    if (action == SUPERVISOR_RESET_AND_CONTROL) {
        controller_reset(&self->controller);
    }
    if (action != SUPERVISOR_FAILSAFE) {
        if (controller_update(&self->controller, sample->y, out)) {
            if (self->preview.gains != NULL) {
                /* feedforward on top of the feedback, within the actuator's limits */
                float ff[FW_MAX_NU];
                unsigned a;
                fw_preview_measure(&self->preview, sample->utime, sample->y);
                fw_preview_step(&self->preview, sample->utime, ff);
                for (a = 0; a < self->gains->nu; a++) {
                    float f = out->force[a] + ff[a];
                    f = (f > self->gains->u_max[a]) ? self->gains->u_max[a] : f;
                    out->force[a] = (f < self->gains->u_min[a]) ? self->gains->u_min[a] : f;
                }
                fw_preview_applied(&self->preview, out->force);
            }
            return FW_MODE_CONTROL;
        }
        /* NaN/Inf from finite inputs: the state is poisoned, start over from zero. */
        controller_reset(&self->controller);
        supervisor_on_output_fault(&self->supervisor);
    }
    self->preview.alpha = 0.0f; /* fades in again after the recovery */
    controller_passive_output(self->gains->nu, out);
    fw_preview_applied(&self->preview, out->force);
    return FW_MODE_FAILSAFE;
}

bool fw_app_on_sample(fw_app_t *self, const fw_sample_t *sample, fw_command_t *cmd)
{
    const fw_state_t before = fw_app_state(self);
    controller_output_t out;
    fw_mode_t mode;

    if (self->has_sample) {
        if (sample->seq == self->last_sample_seq) {
            self->rx_duplicate = saturating_inc(self->rx_duplicate);
            return false;
        }
        if (sample->seq < self->last_sample_seq) {
            self->rx_out_of_order = saturating_inc(self->rx_out_of_order);
            return false;
        }
    }
    /* Gaps (seq > last + 1) are accepted: a lost sample must not stop the loop. */
    self->has_sample = true;
    self->last_sample_seq = sample->seq;
    self->steps++;

    if (self->gains == NULL) {
        controller_passive_output(0, &out); /* no design: no actuator count known */
        mode = FW_MODE_PASSIVE;
    } else {
        mode = supervised_step(self, sample, &out);
    }
    fill_command(self, sample->utime, mode, &out, cmd);

    if (fw_app_state(self) != before) {
        self->transition_pending = true;
    }
    return true;
}

bool fw_app_resend(fw_app_t *self, const fw_sample_t *sample, fw_command_t *cmd)
{
    if (!self->has_sample || !self->has_command || sample->seq != self->last_sample_seq ||
        self->last_command.sample_seq != sample->seq) {
        return false;
    }
    *cmd = self->last_command;
    self->resent = saturating_inc(self->resent);
    return true;
}

void fw_app_on_peer_lost(fw_app_t *self, int64_t now_us, fw_command_t *cmd)
{
    const fw_state_t before = fw_app_state(self);
    controller_output_t out;
    fw_mode_t mode = FW_MODE_PASSIVE;
    if (self->gains != NULL) {
        supervisor_on_peer_lost(&self->supervisor);
        controller_passive_output(self->gains->nu, &out);
        mode = FW_MODE_FAILSAFE;
    } else {
        controller_passive_output(0, &out);
    }
    fill_command(self, now_us, mode, &out, cmd);
    if (fw_app_state(self) != before) {
        self->transition_pending = true;
    }
}

bool fw_app_on_missed_period(fw_app_t *self, int64_t now_us, fw_command_t *cmd)
{
    controller_output_t out;
    /* Stale is only meaningful once samples flow, and a passive config has nothing to protect. */
    if (!self->has_sample || self->gains == NULL) {
        return false;
    }
    if (!supervisor_on_missed_period(&self->supervisor)) {
        return false;
    }
    self->transition_pending = true;
    controller_passive_output(self->gains->nu, &out);
    fill_command(self, now_us, FW_MODE_FAILSAFE, &out, cmd);
    return true;
}

void fw_app_note_rx_error(fw_app_t *self, fw_rx_error_t err)
{
    if (err == FW_RX_OVERSIZED) {
        self->rx_oversized = saturating_inc(self->rx_oversized);
    } else if (err == FW_RX_FORGED) {
        self->rx_forged = saturating_inc(self->rx_forged);
    } else {
        self->rx_malformed = saturating_inc(self->rx_malformed);
    }
}

void fw_app_note_overrun(fw_app_t *self)
{
    self->deadline_overruns = saturating_inc(self->deadline_overruns);
}

void fw_app_note_step_time(fw_app_t *self, int32_t ns)
{
    if (ns > self->step_time_max_ns) {
        self->step_time_max_ns = ns;
    }
}

void fw_app_status(const fw_app_t *self, int64_t utime, fw_status_t *out)
{
    out->utime = utime;
    out->seq = 0;
    out->state = (int8_t)fw_app_state(self);
    out->fault_reason = self->supervisor.fault_reason;
    out->controller = (self->gains != NULL) ? self->gains->name : "passive";
    out->steps = self->steps;
    out->last_sample_seq = self->last_sample_seq;
    out->rx_malformed = self->rx_malformed;
    out->rx_oversized = self->rx_oversized;
    out->rx_duplicate = self->rx_duplicate;
    out->rx_out_of_order = self->rx_out_of_order;
    out->faults = self->supervisor.faults;
    out->deadline_overruns = self->deadline_overruns;
    out->step_time_max_ns = self->step_time_max_ns;
    out->rx_forged = self->rx_forged;
}
