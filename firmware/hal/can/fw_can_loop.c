#include "fw_can_loop.h"

#include <limits.h>
#include <stddef.h>

void fw_can_loop_init(fw_can_loop_t *self, fw_app_t *app, hal_can_t *can, const fw_gains_t *const *designs,
                      unsigned n_designs, uint8_t mode, uint32_t status_every, volatile const int *stop)
{
    self->app = app;
    self->can = can;
    self->hal = hal_can_hal(can);
    self->designs = designs;
    self->n_designs = n_designs;
    self->mode = mode;
    self->status_every = status_every;
    self->status_seq = 0;
    self->next_init_status_ns = 0;
    self->next_tick_ns = 0;
    self->periods = 0;
    self->tick_started = false;
    self->send_failures = 0u;
    self->configs_applied = 0u;
    self->configs_rejected = 0u;
    self->stop = stop;
    can->mode = mode;
}

const fw_gains_t *fw_can_find_design(const fw_gains_t *const *designs, unsigned n, uint32_t id)
{
    unsigned i;
    if (id == 0u) {
        return NULL;
    }
    for (i = 0; i < n && designs[i] != NULL; i++) {
        if (fw_can_name_id(designs[i]->name) == id) {
            return designs[i];
        }
    }
    return NULL;
}

void fw_can_loop_publish_status(fw_can_loop_t *self)
{
    fw_status_t st;
    fw_app_status(self->app, self->hal.now_ns(self->hal.ctx) / 1000, &st);
    st.seq = self->status_seq++;
    if (self->hal.send_status(self->hal.ctx, &st) != 0) {
        self->send_failures++;
    }
}

bool fw_can_loop_config(fw_can_loop_t *self, const fw_can_config_t *cfg)
{
    const fw_gains_t *gains;
    bool ok = false;
    if (cfg->command == FW_CAN_CMD_STATUS_REQUEST) {
        fw_can_loop_publish_status(self);
        return true;
    }
    gains = fw_can_find_design(self->designs, self->n_designs, cfg->controller_id);
    if (cfg->command == FW_CAN_CMD_CONFIGURE && fw_app_state(self->app) == FW_STATE_INIT &&
        cfg->mode <= FW_CAN_MODE_REALTIME && (gains != NULL || cfg->controller_id == 0u) &&
        fw_app_check_gains(gains) == NULL) {
        (void)fw_app_init(self->app, gains);
        self->mode = cfg->mode;
        self->can->mode = cfg->mode;
        self->status_every = cfg->status_every;
        self->tick_started = false;
        self->configs_applied++;
        ok = true;
    } else {
        self->configs_rejected++;
    }
    fw_can_loop_publish_status(self); /* the answer: the host sees the configuration in force */
    return ok;
}

static void send_command(fw_can_loop_t *self, const fw_command_t *cmd)
{
    if (self->hal.send_command(self->hal.ctx, cmd) != 0) {
        self->send_failures++;
    }
}

static int32_t clamp_ns(int64_t ns)
{
    return (int32_t)(ns > INT32_MAX ? INT32_MAX : (ns < 0 ? 0 : ns));
}

static void maybe_publish_status(fw_can_loop_t *self, int64_t count)
{
    const bool transition = fw_app_take_transition(self->app);
    if (transition || (self->status_every > 0u && count % (int64_t)self->status_every == 0)) {
        fw_can_loop_publish_status(self);
    }
}

/* INIT heartbeat; returns the time left to the next one. */
static int64_t init_heartbeat(fw_can_loop_t *self, int64_t now)
{
    if (now >= self->next_init_status_ns) {
        fw_can_loop_publish_status(self);
        self->next_init_status_ns = now + FW_CAN_LOOP_INIT_STATUS_NS;
    }
    return self->next_init_status_ns - now;
}

static bool lockstep_once(fw_can_loop_t *self)
{
    fw_sample_t sample;
    fw_command_t cmd;
    int64_t timeout_ns = -1;
    hal_rx_t rx;
    if (fw_app_state(self->app) == FW_STATE_INIT) {
        timeout_ns = init_heartbeat(self, self->hal.now_ns(self->hal.ctx));
    }
    rx = self->hal.receive(self->hal.ctx, &sample, timeout_ns);
    if (rx == HAL_RX_ERROR) {
        return false;
    }
    if (rx == HAL_RX_SAMPLE) {
        const int64_t t0 = self->hal.now_ns(self->hal.ctx);
        if (fw_app_resend(self->app, &sample, &cmd)) {
            /* the simulator asks again (docs/INTERFACES.md, "Lockstep protocol") */
            send_command(self, &cmd);
            fw_can_loop_publish_status(self);
        } else if (fw_app_on_sample(self->app, &sample, &cmd)) {
            const int64_t t1 = self->hal.now_ns(self->hal.ctx);
            send_command(self, &cmd); /* first: the simulator waits for it */
            fw_app_note_step_time(self->app, clamp_ns(t1 - t0));
            maybe_publish_status(self, self->app->steps);
        }
    }
    return true;
}

/* One period of the fixed-rate loop: sleep to the tick (SysTick on the target), step on the
 * newest sample of the period, stale handling as in the SIL real-time mode. */
static bool realtime_once(fw_can_loop_t *self)
{
    const int64_t period_ns = FW_PERIOD_NS;
    fw_sample_t sample, latest = {0, 0, 0, {0.0f}};
    fw_command_t cmd;
    bool got = false, stepped = false;
    hal_rx_t rx;
    int64_t t0, t1, done;

    if (!self->tick_started) {
        self->next_tick_ns = self->hal.now_ns(self->hal.ctx) + period_ns;
        self->tick_started = true;
    }
    self->hal.sleep_until_ns(self->hal.ctx, self->next_tick_ns);
    if (self->hal.now_ns(self->hal.ctx) < self->next_tick_ns) {
        return true; /* woken early (signal): try again */
    }
    while ((rx = self->hal.receive(self->hal.ctx, &sample, 0)) == HAL_RX_SAMPLE) {
        latest = sample;
        got = true;
    }
    if (rx == HAL_RX_ERROR) {
        return false;
    }
    t0 = self->hal.now_ns(self->hal.ctx);
    if (got && fw_app_on_sample(self->app, &latest, &cmd)) {
        t1 = self->hal.now_ns(self->hal.ctx);
        send_command(self, &cmd);
        fw_app_note_step_time(self->app, clamp_ns(t1 - t0));
        stepped = true;
    }
    if (!stepped && fw_app_on_missed_period(self->app, t0 / 1000, &cmd)) {
        send_command(self, &cmd);
    }
    self->periods++;
    if (fw_app_state(self->app) == FW_STATE_INIT) {
        (void)init_heartbeat(self, t0);
        (void)fw_app_take_transition(self->app);
    } else {
        maybe_publish_status(self, self->periods);
    }
    done = self->hal.now_ns(self->hal.ctx);
    self->next_tick_ns += period_ns;
    if (done > self->next_tick_ns) {
        fw_app_note_overrun(self->app); /* count once, skip the lost ticks, no burst */
        while (self->next_tick_ns <= done) {
            self->next_tick_ns += period_ns;
        }
    }
    return true;
}

bool fw_can_loop_once(fw_can_loop_t *self)
{
    fw_can_config_t cfg;
    if (hal_can_take_config(self->can, &cfg)) {
        (void)fw_can_loop_config(self, &cfg);
    }
    return self->mode == FW_CAN_MODE_REALTIME ? realtime_once(self) : lockstep_once(self);
}

int fw_can_loop_run(fw_can_loop_t *self)
{
    int rc = 0;
    while (self->stop == NULL || !*self->stop) {
        if (!fw_can_loop_once(self)) {
            rc = 1;
            break;
        }
    }
    fw_can_loop_publish_status(self); /* final status */
    return rc;
}
