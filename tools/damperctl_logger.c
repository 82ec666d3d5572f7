/* damperctl-logger: records every message on an LCM URL to a standard LCM log file.
 *
 * Same file format as lcm-logger (read by lcm-logplayer, lcm-spy, lcm.EventLog), one change
 * that matters here: an unbounded subscription queue. lcm-logger keeps LCM's default queue of
 * 30 messages; a lockstep run publishes ~3 messages per simulated millisecond at 20-40x real
 * time, and on this kind of VM a thread woken late by 10 ms or more is common, so lcm-logger
 * drops bursts of messages (measured: 2-10 % of a run, even when paced at 3x real time).
 * Writing is done by a second thread from an in-memory queue: a disk write stalled by page-cache
 * writeback (100 ms and more here) must not stop the LCM thread from taking messages, or the
 * socket overflows (measured: a burst of ~3000 lost messages in a 60 s run before this).
 * The file is created only after the subscription exists, so its existence means "listening".
 * Lockstep runs are recorded by the simulator itself (damperctl-sim --log: it sees every message);
 * this logger records real-time runs from the bus and counts what it did not get: gaps in the seq
 * of SENSORS, TRUTH, COMMANDS and CONTROLLER_STATUS (int64 seq after fingerprint and utime),
 * printed at exit.
 *
 * usage: damperctl-logger --lcm-url URL FILE   (SIGINT/SIGTERM: flush, close, print count)
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/time.h>

#include <lcm/lcm.h>

static volatile sig_atomic_t g_stop = 0;
static void on_signal(int sig) { (void)sig; g_stop = 1; }

typedef struct queued {
    struct queued *next;
    int64_t timestamp;
    int32_t channellen, datalen;
    char bytes[];  /* channel '\0' data */
} queued_t;

/* Channels whose messages carry int64 seq at byte 16 (docs/INTERFACES.md). */
static const char *const seq_channels[] = {"SENSORS", "TRUTH", "COMMANDS", "CONTROLLER_STATUS"};
#define N_SEQ_CHANNELS 4

typedef struct {
    int seen;
    int64_t last;
    long long lost;
} seq_track_t;

typedef struct {
    lcm_eventlog_t *log;
    seq_track_t seq[N_SEQ_CHANNELS];
    pthread_mutex_t lock;
    pthread_cond_t ready;
    queued_t *head, *tail;
    int done;
    long long events;
    int write_failed;
} logger_t;

static void track_seq(logger_t *lg, const char *channel, const uint8_t *data, size_t len)
{
    int i, b;
    for (i = 0; i < N_SEQ_CHANNELS; i++) {
        if (strcmp(channel, seq_channels[i]) == 0) break;
    }
    if (i == N_SEQ_CHANNELS || len < 24) return;
    uint64_t u = 0;
    for (b = 16; b < 24; b++) u = (u << 8) | data[b];
    const int64_t seq = (int64_t)u;
    seq_track_t *t = &lg->seq[i];
    if (t->seen && seq > t->last + 1) t->lost += (long long)(seq - t->last - 1);
    if (!t->seen || seq > t->last) t->last = seq;
    t->seen = 1;
}

static void on_message(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    logger_t *lg = (logger_t *)user;
    track_seq(lg, channel, (const uint8_t *)rbuf->data, rbuf->data_size);
    const size_t clen = strlen(channel);
    queued_t *q = malloc(sizeof *q + clen + 1 + rbuf->data_size);
    if (!q) { lg->write_failed = 1; return; }
    q->next = NULL;
    q->timestamp = rbuf->recv_utime;
    q->channellen = (int32_t)clen;
    q->datalen = (int32_t)rbuf->data_size;
    memcpy(q->bytes, channel, clen + 1);
    memcpy(q->bytes + clen + 1, rbuf->data, rbuf->data_size);
    pthread_mutex_lock(&lg->lock);
    if (lg->tail) lg->tail->next = q; else lg->head = q;
    lg->tail = q;
    pthread_cond_signal(&lg->ready);
    pthread_mutex_unlock(&lg->lock);
}

static void *writer(void *user)
{
    logger_t *lg = (logger_t *)user;
    for (;;) {
        pthread_mutex_lock(&lg->lock);
        while (!lg->head && !lg->done) pthread_cond_wait(&lg->ready, &lg->lock);
        queued_t *batch = lg->head;
        lg->head = lg->tail = NULL;
        const int done = lg->done;
        pthread_mutex_unlock(&lg->lock);
        while (batch) {
            queued_t *next = batch->next;
            lcm_eventlog_event_t ev;
            memset(&ev, 0, sizeof ev);
            ev.timestamp = batch->timestamp;
            ev.channellen = batch->channellen;
            ev.channel = batch->bytes;
            ev.datalen = batch->datalen;
            ev.data = batch->bytes + batch->channellen + 1;
            if (lcm_eventlog_write_event(lg->log, &ev) != 0) lg->write_failed = 1;
            else lg->events++;
            free(batch);
            batch = next;
        }
        if (done) return NULL;
    }
}

int main(int argc, char **argv)
{
    const char *url = NULL, *path = NULL;
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--lcm-url") && i + 1 < argc) url = argv[++i];
        else if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) {
            printf("usage: damperctl-logger --lcm-url URL FILE\n"
                   "Records every LCM message on URL to FILE (LCM log format) until SIGINT/SIGTERM.\n");
            return 0;
        } else if (argv[i][0] == '-') {
            fprintf(stderr, "damperctl-logger: unknown option '%s'\n", argv[i]);
            return 2;
        } else if (!path) path = argv[i];
        else { fprintf(stderr, "damperctl-logger: one FILE only ('%s')\n", argv[i]); return 2; }
    }
    if (!url || !path) { fprintf(stderr, "damperctl-logger: usage: --lcm-url URL FILE\n"); return 2; }

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    lcm_t *lcm = lcm_create(url);
    if (!lcm) {
        fprintf(stderr, "damperctl-logger: cannot open LCM on %s (multicast route? as root: "
                        "ip route add 224.0.0.0/4 dev lo)\n", url);
        return 3;
    }
    logger_t lg;
    memset(&lg, 0, sizeof lg);
    pthread_mutex_init(&lg.lock, NULL);
    pthread_cond_init(&lg.ready, NULL);
    lcm_subscription_t *sub = lcm_subscribe(lcm, ".*", on_message, &lg);
    lcm_subscription_set_queue_capacity(sub, 0); /* unbounded: keep every message */
    lg.log = lcm_eventlog_create(path, "w");
    if (!lg.log) {
        fprintf(stderr, "damperctl-logger: cannot create %s: %s\n", path, strerror(errno));
        lcm_destroy(lcm);
        return 1;
    }
    pthread_t writer_thread;
    if (pthread_create(&writer_thread, NULL, writer, &lg) != 0) {
        fprintf(stderr, "damperctl-logger: cannot start the writer thread\n");
        return 1;
    }
    struct pollfd pfd = {lcm_get_fileno(lcm), POLLIN, 0};
    while (!g_stop) {
        int r = poll(&pfd, 1, 100);
        if (r > 0 && lcm_handle(lcm) != 0) break;
    }
    /* drain what is already queued before closing */
    while (lcm_handle_timeout(lcm, 50) > 0) {
    }
    pthread_mutex_lock(&lg.lock);
    lg.done = 1;
    pthread_cond_signal(&lg.ready);
    pthread_mutex_unlock(&lg.lock);
    pthread_join(writer_thread, NULL);
    lcm_eventlog_destroy(lg.log);
    lcm_unsubscribe(lcm, sub);
    lcm_destroy(lcm);
    fprintf(stderr, "damperctl-logger: %lld events -> %s; lost (seq gaps):", lg.events, path);
    for (int i = 0; i < N_SEQ_CHANNELS; i++) {
        fprintf(stderr, " %s %lld", seq_channels[i], lg.seq[i].lost);
    }
    fprintf(stderr, "\n");
    return lg.write_failed ? 1 : 0;
}
