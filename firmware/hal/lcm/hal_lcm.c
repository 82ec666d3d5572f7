/* LCM HAL: the only firmware file that knows about LCM. */
#define _GNU_SOURCE /* ppoll */
#include "hal_lcm.h"

#include <errno.h>
#include <poll.h>
#include <string.h>
#include <time.h>

#include "damperctl_msgs_actuator_command_t.h"
#include "damperctl_msgs_controller_status_t.h"
#include "damperctl_msgs_road_preview_t.h"
#include "damperctl_msgs_sensor_sample_t.h"
#include "preview_msg.h"

static int64_t monotonic_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

static struct timespec to_timespec(int64_t ns)
{
    struct timespec ts;
    ts.tv_sec = (time_t)(ns / 1000000000LL);
    ts.tv_nsec = (long)(ns % 1000000000LL);
    return ts;
}

void hal_lcm_init(hal_lcm_t *self, fw_app_t *app)
{
    damperctl_msgs_sensor_sample_t probe;
    damperctl_msgs_road_preview_t preview_probe;
    memset(self, 0, sizeof(*self));
    memset(&preview_probe, 0, sizeof(preview_probe));
    self->preview_max_bytes = damperctl_msgs_road_preview_t_encoded_size(&preview_probe);
    self->fd = -1;
    self->app = app;
    memset(&probe, 0, sizeof(probe));
    /* sensor_sample_t has only fixed-size fields, so every valid encoding has this length. */
    self->sensor_max_bytes = damperctl_msgs_sensor_sample_t_encoded_size(&probe);
    run_auth_none(&self->auth);
}

void hal_lcm_set_key(hal_lcm_t *self, const uint8_t secret[RUN_AUTH_KEY_FILE_BYTES])
{
    run_auth_init(&self->auth, secret);
}

static void note_rx_error(hal_lcm_t *self, fw_rx_error_t err)
{
    if (self->app != NULL) {
        fw_app_note_rx_error(self->app, err);
    }
}

hal_lcm_rx_result_t hal_lcm_handle_sensor_bytes(hal_lcm_t *self, const void *buf, size_t len)
{
    damperctl_msgs_sensor_sample_t msg;
    int i;

    if (len > (size_t)self->sensor_max_bytes || len > sizeof(self->rx_buf)) {
        note_rx_error(self, FW_RX_OVERSIZED);
        return HAL_LCM_RX_OVERSIZED;
    }
    /* decode checks the fingerprint and every read against len (truncation) */
    if (damperctl_msgs_sensor_sample_t_decode(buf, 0, (int)len, &msg) < 0 || msg.n_y < 0 ||
        msg.n_y > FW_MAX_NY) {
        note_rx_error(self, FW_RX_MALFORMED);
        return HAL_LCM_RX_MALFORMED;
    }
    /* a keyed run uses nothing of a message whose tag does not verify: not its seq either */
    if (len > 0) {
        memcpy(self->rx_buf, buf, len);
    }
    if (!run_auth_verify(&self->auth, self->rx_buf, len)) {
        note_rx_error(self, FW_RX_FORGED);
        return HAL_LCM_RX_FORGED;
    }
    if (self->pending) {
        self->superseded++;
    }
    self->pending_sample.utime = msg.utime;
    self->pending_sample.seq = msg.seq;
    self->pending_sample.n_y = msg.n_y;
    for (i = 0; i < FW_MAX_NY; i++) {
        /* entries >= n_y are not data: zero them so nothing stale can leak in */
        self->pending_sample.y[i] = (i < msg.n_y) ? msg.y[i] : 0.0f;
    }
    self->pending = true;
    return HAL_LCM_RX_DELIVERED;
}

hal_lcm_rx_result_t hal_lcm_handle_preview_bytes(hal_lcm_t *self, const void *buf, size_t len)
{
    damperctl_msgs_road_preview_t msg;
    fw_preview_frame_t frame;
    if (len != (size_t)self->preview_max_bytes || len > sizeof(self->preview_buf)) {
        note_rx_error(self, len > (size_t)self->preview_max_bytes ? FW_RX_OVERSIZED : FW_RX_MALFORMED);
        return len > (size_t)self->preview_max_bytes ? HAL_LCM_RX_OVERSIZED : HAL_LCM_RX_MALFORMED;
    }
    if (damperctl_msgs_road_preview_t_decode(buf, 0, (int)len, &msg) < 0 || msg.n_tracks < 0 ||
        msg.n_tracks > FW_PREVIEW_MAX_TRACKS || msg.n_points < 0 || msg.n_points > FW_PREVIEW_MAX_POINTS) {
        note_rx_error(self, FW_RX_MALFORMED);
        return HAL_LCM_RX_MALFORMED;
    }
    memcpy(self->preview_buf, buf, len);
    if (!run_auth_verify(&self->auth, self->preview_buf, len)) {
        note_rx_error(self, FW_RX_FORGED);
        return HAL_LCM_RX_FORGED;
    }
    (void)fw_preview_frame_from_msg(&msg, &frame); /* n_tracks, n_points checked above */
    if (self->app != NULL) {
        fw_app_on_preview(self->app, &frame);
    }
    self->preview_frames++;
    return HAL_LCM_RX_DELIVERED;
}

static void on_preview_message(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    (void)hal_lcm_handle_preview_bytes((hal_lcm_t *)user, rbuf->data, rbuf->data_size);
}

static void on_sensor_message(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    (void)hal_lcm_handle_sensor_bytes((hal_lcm_t *)user, rbuf->data, rbuf->data_size);
}

int hal_lcm_open(hal_lcm_t *self, const char *url, const sigset_t *wait_mask)
{
    self->lcm = lcm_create(url);
    if (self->lcm == NULL) {
        return -1;
    }
    self->has_wait_mask = (wait_mask != NULL);
    if (wait_mask != NULL) {
        self->wait_mask = *wait_mask;
    }
    /* raw subscription: we decode (and count malformed input) ourselves */
    self->sub = lcm_subscribe(self->lcm, HAL_LCM_CHANNEL_SENSORS, on_sensor_message, self);
    self->preview_sub = lcm_subscribe(self->lcm, HAL_LCM_CHANNEL_PREVIEW, on_preview_message, self);
    self->fd = lcm_get_fileno(self->lcm);
    if (self->sub == NULL || self->preview_sub == NULL || self->fd < 0) {
        hal_lcm_close(self);
        return -2;
    }
    return 0;
}

void hal_lcm_close(hal_lcm_t *self)
{
    if (self->lcm != NULL) {
        if (self->sub != NULL) {
            lcm_unsubscribe(self->lcm, self->sub);
        }
        if (self->preview_sub != NULL) {
            lcm_unsubscribe(self->lcm, self->preview_sub);
        }
        lcm_destroy(self->lcm);
    }
    self->lcm = NULL;
    self->sub = NULL;
    self->preview_sub = NULL;
    self->fd = -1;
}

static bool take_pending(hal_lcm_t *self, fw_sample_t *sample)
{
    if (!self->pending) {
        return false;
    }
    *sample = self->pending_sample;
    self->pending = false;
    return true;
}

static hal_rx_t lcm_receive(void *ctx, fw_sample_t *sample, int64_t timeout_ns)
{
    hal_lcm_t *self = (hal_lcm_t *)ctx;
    const int64_t deadline = (timeout_ns > 0) ? monotonic_ns() + timeout_ns : 0;

    if (take_pending(self, sample)) {
        return HAL_RX_SAMPLE;
    }
    if (self->lcm == NULL) {
        return HAL_RX_TIMEOUT;
    }
    for (;;) {
        struct pollfd pfd;
        struct timespec wait;
        const struct timespec *wait_ptr = NULL;
        int ready;

        if (timeout_ns == 0) {
            wait = to_timespec(0);
            wait_ptr = &wait;
        } else if (timeout_ns > 0) {
            const int64_t left = deadline - monotonic_ns();
            wait = to_timespec(left > 0 ? left : 0);
            wait_ptr = &wait;
        }
        pfd.fd = self->fd;
        pfd.events = POLLIN;
        pfd.revents = 0;
        ready = ppoll(&pfd, 1, wait_ptr, self->has_wait_mask ? &self->wait_mask : NULL);
        if (ready < 0) {
            return (errno == EINTR) ? HAL_RX_TIMEOUT : HAL_RX_ERROR;
        }
        if (ready == 0) {
            return HAL_RX_TIMEOUT;
        }
        /* one queued message is dispatched; it may be malformed (then wait on) */
        if (lcm_handle(self->lcm) != 0) {
            return HAL_RX_ERROR;
        }
        if (take_pending(self, sample)) {
            return HAL_RX_SAMPLE;
        }
        if (timeout_ns > 0 && monotonic_ns() >= deadline) {
            return HAL_RX_TIMEOUT;
        }
    }
}

/* The encoded message in tx_buf (len bytes, auth_tag 0 last) gets its tag (keyed run). */
static int sign(hal_lcm_t *self, int len)
{
    if (len < 0 || run_auth_sign(&self->auth, self->tx_buf, (size_t)len) != 0) {
        return -1;
    }
    return len;
}

int hal_lcm_encode_command(hal_lcm_t *self, const fw_command_t *cmd)
{
    damperctl_msgs_actuator_command_t msg;
    int i;
    memset(&msg, 0, sizeof(msg));
    msg.utime = cmd->utime;
    msg.seq = cmd->seq;
    msg.sample_seq = cmd->sample_seq;
    msg.mode = cmd->mode;
    msg.n_u = cmd->n_u;
    for (i = 0; i < FW_MAX_NU; i++) {
        msg.force[i] = cmd->force[i];
        msg.voltage[i] = cmd->voltage[i];
    }
    return sign(self, damperctl_msgs_actuator_command_t_encode(self->tx_buf, 0, (int)sizeof(self->tx_buf), &msg));
}

int hal_lcm_encode_status(hal_lcm_t *self, const fw_status_t *status)
{
    damperctl_msgs_controller_status_t msg;
    memset(&msg, 0, sizeof(msg));
    msg.utime = status->utime;
    msg.seq = status->seq;
    msg.state = status->state;
    msg.fault_reason = status->fault_reason;
    /* the encoder only reads the string; lcm-gen just does not declare it const */
    msg.controller = (char *)(uintptr_t)(status->controller != NULL ? status->controller : "");
    msg.steps = status->steps;
    msg.last_sample_seq = status->last_sample_seq;
    msg.rx_malformed = status->rx_malformed;
    msg.rx_oversized = status->rx_oversized;
    msg.rx_duplicate = status->rx_duplicate;
    msg.rx_out_of_order = status->rx_out_of_order;
    msg.faults = status->faults;
    msg.deadline_overruns = status->deadline_overruns;
    msg.step_time_max_ns = status->step_time_max_ns;
    msg.rx_forged = status->rx_forged;
    return sign(self, damperctl_msgs_controller_status_t_encode(self->tx_buf, 0, (int)sizeof(self->tx_buf), &msg));
}

static int lcm_send_command(void *ctx, const fw_command_t *cmd)
{
    hal_lcm_t *self = (hal_lcm_t *)ctx;
    const int len = hal_lcm_encode_command(self, cmd);
    if (len < 0 || self->lcm == NULL) {
        return -1;
    }
    return lcm_publish(self->lcm, HAL_LCM_CHANNEL_COMMANDS, self->tx_buf, (unsigned)len);
}

static int lcm_send_status(void *ctx, const fw_status_t *status)
{
    hal_lcm_t *self = (hal_lcm_t *)ctx;
    const int len = hal_lcm_encode_status(self, status);
    if (len < 0 || self->lcm == NULL) {
        return -1;
    }
    return lcm_publish(self->lcm, HAL_LCM_CHANNEL_STATUS, self->tx_buf, (unsigned)len);
}

static int64_t lcm_now_ns(void *ctx)
{
    (void)ctx;
    return monotonic_ns();
}

static void lcm_sleep_until_ns(void *ctx, int64_t deadline_ns)
{
    const struct timespec ts = to_timespec(deadline_ns);
    (void)ctx;
    /* returns early on a signal (EINTR) so the caller can look at its stop flag */
    (void)clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
}

hal_t hal_lcm_hal(hal_lcm_t *self)
{
    hal_t hal;
    hal.ctx = self;
    hal.receive = lcm_receive;
    hal.send_command = lcm_send_command;
    hal.send_status = lcm_send_status;
    hal.now_ns = lcm_now_ns;
    hal.sleep_until_ns = lcm_sleep_until_ns;
    return hal;
}
