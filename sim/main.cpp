// damperctl-sim: the plant, in lockstep or real time with the firmware over LCM
// (docs/INTERFACES.md, "Lockstep protocol" and "Sim command line").
#include <signal.h>
#include <sys/prctl.h>
#include <time.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <vector>

#include "lcm_util.hpp"
#include "log_writer.hpp"
#include "period_log.hpp"
#include "plant_file.hpp"
#include "rto.hpp"
#include "sim_app.hpp"

extern "C" {
#include "damperctl_msgs_controller_status_t.h"
#include "rt_posix.h"
#include "damperctl_msgs_run_info_t.h"
#include "crc32c.h"
#include "run_auth.h"
#include "key_file.h"
}

using namespace damperctl::sim;

namespace {

constexpr const char* kProgram = "damperctl-sim";

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct CommandInbox {
  bool realtime = false;
  std::int64_t wanted_seq = -1;  // lockstep: the sample_seq being waited for
  bool matched = false;          // lockstep: a command for wanted_seq arrived
  double matched_at = 0.0;       // lockstep: [s] monotonic, when it arrived
  std::int64_t duplicates = 0;   // lockstep: answers to earlier samples (a re-send was spurious)
  bool fresh = false;            // real time: a command arrived since the last period
  damperctl_msgs_actuator_command_t latest{};
  std::int64_t undecodable = 0;
  // lockstep (issue 21): the bytes of the last answers taken, so that another command for one of
  // those samples (an impostor's, or the firmware's after an impostor's) is counted, not ignored
  struct Taken {
    std::int64_t seq = -1;
    std::size_t len = 0;
    unsigned char bytes[256];
    std::int64_t sends = 0;    // SENSORS copies of this sample published (first send + re-sends)
    std::int64_t answers = 0;  // authentic COMMANDS heard for it: the firmware answers each copy once
  };
  static constexpr int kTaken = 64;
  Taken taken[kTaken];
  std::int64_t conflicting = 0;  // a command for a taken sample whose bytes differ from the one taken
  std::int64_t unexpected = 0;   // a command for a sample not yet published
  // keyed run (docs/INTERFACES.md "Authenticated run"): messages whose tag does not verify, and
  // authentic ones heard more often than the firmware can have sent them (a replay)
  std::int64_t forged = 0;
  std::int64_t replayed = 0;
  std::int64_t last_seq = -1;  // real time, keyed: the seq of the newest command taken
  Taken& slot(std::int64_t seq) { return taken[static_cast<std::size_t>(seq) % kTaken]; }
  // A sample published (sends = 1) or published again (sends + 1).
  void sent(std::int64_t seq) {
    Taken& t = slot(seq);
    if (t.seq != seq) {
      t.seq = seq;
      t.len = 0;
      t.sends = t.answers = 0;
    }
    ++t.sends;
  }
  // One more authentic answer to sample seq; true when that is more than its copies sent.
  bool answer_is_replay(std::int64_t seq) {
    if (seq < 0) return false;
    Taken& t = slot(seq);
    if (t.seq != seq) return false;  // outside the window of the last kTaken samples: never taken anyway
    return ++t.answers > t.sends;
  }
  void remember(std::int64_t seq, const void* data, std::size_t len) {
    Taken& t = slot(seq);
    t.len = len < sizeof t.bytes ? len : sizeof t.bytes;
    std::memcpy(t.bytes, data, t.len);
  }
  void compare(std::int64_t seq, const void* data, std::size_t len) {
    if (seq < 0) return;
    const Taken& t = taken[static_cast<std::size_t>(seq) % kTaken];
    if (t.seq == seq && t.len > 0 && (t.len != len || std::memcmp(t.bytes, data, len) != 0)) ++conflicting;
  }
};

std::int64_t wall_utime() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

void usage() {
  std::printf(
      "usage: %s --plant FILE --road hump|sine|iso --speed-kmh V --duration S [options]\n"
      "       %s --plant FILE --road earthquake --record FILE --record-dt S --time-scale K [options]\n"
      "The plant side of the SIL loop: publishes TRUTH then SENSORS every period, takes the\n"
      "force from COMMANDS (docs/INTERFACES.md).\n\n%s"
      "  --lcm-url URL             (default %s)\n"
      "  --mode lockstep|realtime  (default lockstep)\n"
      "  --wait-ready-ms MS        wait for CONTROLLER_STATUS before the first sample (default 10000,\n"
      "                            0 = do not wait)\n"
      "  --command-timeout-ms MS   lockstep: no command for a sample within MS (re-sends included)\n"
      "                            and after as many unanswered sends as the observed loss makes\n"
      "                            unlikely (< 1e-9) for a live firmware: dead, exit 4 (default\n"
      "                            1000; at the latest MS + %d x --resend-max-ms)\n"
      "  --resend-ms MS            lockstep: re-send timeout (RTO) before the first round trip is\n"
      "                            measured, and its floor (default 1). Then RTO = SRTT + 4 RTTVAR\n"
      "                            of the measured round trip (RFC 6298; none from re-sent samples),\n"
      "                            doubled on each unanswered send beyond those the observed loss\n"
      "                            explains, x 1.25 on each spurious re-send (a late duplicate\n"
      "                            answer; decays); docs/INTERFACES.md \"Lockstep protocol\"\n"
      "  --resend-max-ms MS        lockstep: ceiling of the RTO and its backoff (default 100; below\n"
      "                            the firmware's --peer-timeout-ms)\n"
      "  --log FILE                lockstep: write the run's log (LCM log format, event times in\n"
      "                            simulated time): RUN_INFO, every CONTROLLER_STATUS heard, and\n"
      "                            per period the sample sent, the command that answered it and\n"
      "                            the plant outputs, in PERIODS blocks (period_block_t), with the\n"
      "                            TRUTH (full state) every --truth-decimation periods\n"
      "  --log-block-periods N     periods per PERIODS block (default 100; 0: one SENSORS, COMMANDS\n"
      "                            and TRUTH event per period instead, ~10x larger)\n"
      "  --truth-decimation N      log the TRUTH of every N-th period (default 1: every period)\n"
      "  --run-info FILE           with --log: an encoded run_info_t, the log's first event\n"
      "  --auth-key-file FILE      the run's secret (16-byte SipHash key, 8-byte run id; this user's\n"
      "                            file, mode 0600): SENSORS are tagged; COMMANDS and\n"
      "                            CONTROLLER_STATUS whose tag does not verify, or that repeat\n"
      "                            (more answers than copies sent, an older status), are dropped\n"
      "                            and counted (docs/INTERFACES.md \"Authenticated run\")\n"
      "  --max-speed F             lockstep at most F x real time (0 = unlimited; a logger must keep up)\n"
      "  --rt-priority P           realtime: SCHED_FIFO priority 1..99 and locked memory (default %d;\n"
      "                            0: normal scheduler); refused -> a message, runs on\n"
      "  --latency-json FILE       realtime: write the wake-up latency [us] {p50,p99,p999,max}, overruns\n"
      "                            and steps at exit\n"
      "  --cpu N                   pin to CPU N. Start the firmware (and lcm-logger) on the same CPU\n"
      "                            (e.g. taskset -c N): on a VM, cross-CPU wake-ups dominate the\n"
      "                            LCM round trip\n\n"
      "exit: 0 done, 2 bad option or plant file, 3 LCM unusable or firmware not ready,\n"
      "      4 firmware dead (lockstep: no command within --command-timeout-ms and the sends the loss\n"
      "        explains), 130 interrupted\n",
      kProgram, kProgram, sim_options_help().c_str(), kDefaultLcmUrl, LossEstimator::max_sends_before_dead(),
      RT_DEFAULT_PRIORITY);
}

// Pre-encoded fixed-size messages: encode into these buffers, never allocate in the loop.
struct Outbox {
  std::vector<unsigned char> truth, sensors, preview;
  damperctl_msgs_plant_truth_t truth_msg{};
  damperctl_msgs_sensor_sample_t sensor_msg{};
  damperctl_msgs_road_preview_t preview_msg{};
  Outbox() {
    preview.resize(static_cast<std::size_t>(damperctl_msgs_road_preview_t_encoded_size(&preview_msg)));
    truth.resize(static_cast<std::size_t>(damperctl_msgs_plant_truth_t_encoded_size(&truth_msg)));
    sensors.resize(static_cast<std::size_t>(damperctl_msgs_sensor_sample_t_encoded_size(&sensor_msg)));
  }
};

class LcmRun {
 public:
  LcmRun(const SimOptions& opt, SimSession& session, lcm_t* lcm, LogWriter* log, PeriodLog* periods,
         int truth_decimation, const RtoConfig& rto)
      : opt_(opt), session_(session), lcm_(lcm), fd_(lcm_get_fileno(lcm)), log_(log), periods_(periods),
        truth_decimation_(truth_decimation), rto_(rto) {
    inbox_.realtime = opt.mode == RunMode::realtime;
  }

  // Returns an exit code.
  int run(RunSummary& summary, const std::vector<unsigned char>& run_info) {
    if (log_ && !run_info.empty()) log_->write(0, "RUN_INFO", run_info.data(), run_info.size());
    // Statuses: the readiness signal, logged (lockstep --log), and the end-of-run handshake.
    lcm_subscription_t* status_sub = lcm_subscribe(lcm_, "CONTROLLER_STATUS", on_status, this);
    lcm_subscription_set_queue_capacity(status_sub, 0);  // unbounded: every status is logged
    if (opt_.wait_ready_ms > 0 && !wait_ready()) {
      std::fprintf(stderr, "%s: firmware not ready on %s (no CONTROLLER_STATUS within %d ms)\n", kProgram,
                   opt_.lcm_url.c_str(), opt_.wait_ready_ms);
      lcm_unsubscribe(lcm_, status_sub);
      return kExitLcm;
    }
    lcm_subscription_t* sub = lcm_subscribe(lcm_, "COMMANDS", on_command, this);
    const double wall0 = monotonic_s();
    const int rc = opt_.mode == RunMode::lockstep ? lockstep(summary) : realtime(summary);
    // a run cut short keeps the periods so far (the last one may be unanswered)
    if (periods_) periods_->flush(log_ts_);
    summary.wall_s = monotonic_s() - wall0;
    summary.sim_s = static_cast<double>(summary.steps) * session_.period_s();
    summary.commands_invalid += inbox_.undecodable;
    summary.samples_resent = resent_;
    if (rto_.measured()) {
      summary.rtt_samples = rto_.samples();
      summary.srtt_s = rto_.srtt();
      summary.rttvar_s = rto_.rttvar();
      summary.rtt_min_s = rto_.min_rtt();
      summary.rtt_max_s = rto_.max_rtt();
      summary.rto_s = rto_.rto();
      summary.loss_estimate = loss_.loss();
      summary.spurious_resends = duplicates_seen_;
      summary.rto_factor = rto_.spurious_factor();
      summary.rtt_p50_s = rtt_hist_.quantile(0.5);
      summary.rtt_p99_s = rtt_hist_.quantile(0.99);
      summary.rtt_p999_s = rtt_hist_.quantile(0.999);
    }
    summary.commands_conflicting = inbox_.conflicting;
    summary.commands_unexpected = inbox_.unexpected;
    if (auth_.keyed) {
      summary.commands_forged = inbox_.forged;
      summary.commands_replayed = inbox_.replayed;
      summary.status_forged = status_forged_;
      summary.status_replayed = status_replayed_;
    }
    lcm_unsubscribe(lcm_, sub);
    lcm_unsubscribe(lcm_, status_sub);
    return rc;
  }

 private:
  static void on_command(const lcm_recv_buf_t* rbuf, const char*, void* user) {
    auto* self = static_cast<LcmRun*>(user);
    CommandInbox* in = &self->inbox_;
    damperctl_msgs_actuator_command_t msg;
    if (damperctl_msgs_actuator_command_t_decode(rbuf->data, 0, static_cast<int>(rbuf->data_size), &msg) < 0) {
      ++in->undecodable;
      return;
    }
    // a keyed run applies, logs and compares nothing of a command whose tag does not verify
    if (!self->authentic(rbuf)) {
      ++in->forged;
      return;
    }
    if (in->realtime) {
      if (self->auth_.keyed && msg.seq <= in->last_seq) {
        ++in->replayed;  // the firmware sends each command once, seq + 1 each
        return;
      }
      in->last_seq = msg.seq;
      in->latest = msg;
      in->fresh = true;
    } else if (self->auth_.keyed && in->answer_is_replay(msg.sample_seq)) {
      ++in->replayed;  // more copies than SENSORS copies sent: not the firmware's (nor a DSACK)
    } else if (!in->matched && msg.sample_seq == in->wanted_seq) {
      // the first answer to the sample being waited for; later copies (answers to re-sent
      // samples) and answers to older samples are dropped by sample_seq
      in->latest = msg;
      in->matched = true;
      in->matched_at = monotonic_s();
      in->remember(msg.sample_seq, rbuf->data, rbuf->data_size);
      if (self->periods_) self->periods_->command(msg, self->log_ts_);
      else if (self->log_) self->log_->write(self->log_ts_, "COMMANDS", rbuf->data, rbuf->data_size);
    } else if (in->wanted_seq >= 0 && msg.sample_seq > in->wanted_seq) {
      ++in->unexpected;   // the firmware answers only samples it was sent
    } else {
      // a repeat is the same message (docs/INTERFACES.md, lockstep 4.): other bytes are not the firmware's
      in->compare(msg.sample_seq, rbuf->data, rbuf->data_size);
      // The firmware answers every copy of a sample it gets: a second answer to an earlier sample
      // means that the copy it answers was sent again although the first had arrived (DSACK's evidence).
      if (msg.sample_seq >= 0 && msg.sample_seq < in->wanted_seq) ++in->duplicates;
    }
  }

  // Keyed run: the message's tag verifies under the run's key (always true unkeyed).
  bool authentic(const lcm_recv_buf_t* rbuf) {
    if (!auth_.keyed) return true;
    if (rbuf->data_size > sizeof rx_scratch_) return false;
    std::memcpy(rx_scratch_, rbuf->data, rbuf->data_size);
    return run_auth_verify(&auth_, rx_scratch_, rbuf->data_size);
  }

  static void on_status(const lcm_recv_buf_t* rbuf, const char*, void* user) {
    auto* self = static_cast<LcmRun*>(user);
    damperctl_msgs_controller_status_t st;
    const bool decoded =
        damperctl_msgs_controller_status_t_decode(rbuf->data, 0, static_cast<int>(rbuf->data_size), &st) >= 0;
    if (self->auth_.keyed) {
      // a keyed run hears only the firmware: neither readiness, nor the log, nor the end of the
      // run from a status whose tag does not verify or that repeats an older one (seq + 1 each)
      if (!decoded || !self->authentic(rbuf)) {
        ++self->status_forged_;
        if (decoded) damperctl_msgs_controller_status_t_decode_cleanup(&st);
        return;
      }
      if (st.seq <= self->status_seq_) {
        ++self->status_replayed_;
        damperctl_msgs_controller_status_t_decode_cleanup(&st);
        return;
      }
      self->status_seq_ = st.seq;
    }
    self->ready_ = true;
    if (self->log_) self->log_->write(self->log_ts_, "CONTROLLER_STATUS", rbuf->data, rbuf->data_size);
    if (!decoded) return;
    if (st.last_sample_seq == self->final_seq_) self->final_status_ = true;
    damperctl_msgs_controller_status_t_decode_cleanup(&st);
  }

  bool wait_ready() {
    const double deadline = monotonic_s() + 1e-3 * opt_.wait_ready_ms;
    while (!ready_ && !g_stop && monotonic_s() < deadline) handle_one_until(lcm_, fd_, deadline);
    return ready_;
  }

  // Lockstep: waits for `*done` (set by a handler) after a send at `sent_at`, publishing the
  // SENSORS of the sample again (the same bytes) each time the re-send timeout expires (sim/rto.hpp:
  // estimated from the round trip, backed off). `exchange`: the wait for a sample's command,
  // which measures the round trip (Karn: only when it was not sent again) and the loss.
  // Returns false when the firmware is dead: unanswered for --command-timeout-ms and for as many
  // sends as the observed loss makes unlikely for a live one, or for the hard bound beyond.
  bool await(const bool* done, double sent_at, bool exchange) {
    if (exchange) {
      for (; duplicates_seen_ < inbox_.duplicates; ++duplicates_seen_) {
        rto_.on_spurious();
        loss_.on_spurious();
      }
    }
    const double soft = sent_at + 1e-3 * opt_.command_timeout_ms;
    const double hard = soft + LossEstimator::max_sends_before_dead() * rto_.config().max_s;
    const int need = loss_.sends_before_dead();
    const int explained = loss_.explained_resends();
    int timeouts = 0;  // sends of this sample whose timeout expired unanswered
    double next = sent_at + rto_.rto();
    while (!*done && !g_stop) {
      const double check = monotonic_s() < soft ? soft : hard;
      handle_one_until(lcm_, fd_, next < check ? next : check);
      if (*done || g_stop) break;
      const double now = monotonic_s();
      const bool expired = now >= next;
      if (expired) ++timeouts;
      if (now >= hard || (now >= soft && timeouts >= need)) {
        dead_wait_s_ = now - sent_at;
        dead_timeouts_ = timeouts;
        dead_need_ = need;
        return false;
      }
      if (expired) {
        if (lcm_publish(lcm_, "SENSORS", out_.sensors.data(), static_cast<unsigned>(sensors_len_)) != 0) return false;
        inbox_.sent(current_sample_);
        ++resent_;
        rto_.on_timeout(timeouts, explained);
        next = now + rto_.rto();
      }
    }
    if (*done && exchange) {
      if (timeouts == 0) {
        rto_.on_rtt(inbox_.matched_at - sent_at);
        rtt_hist_.add(inbox_.matched_at - sent_at);
      } else {
        rto_.on_answer_after_resend();
      }
      loss_.on_answered(timeouts);
    }
    return *done;
  }

  void explain_dead(const char* what, std::int64_t k) const {
    std::fprintf(stderr,
                 "%s: firmware dead (no %s for sample %lld within %d ms; waited %.0f ms, %d sends unanswered, "
                 "%d needed at the observed loss of %.1f %%; %lld samples re-sent in the run)\n",
                 kProgram, what, static_cast<long long>(k), opt_.command_timeout_ms, 1e3 * dead_wait_s_,
                 dead_timeouts_, dead_need_, 100.0 * loss_.loss(), static_cast<long long>(resent_));
  }

  // The road preview frame of sample k, if one is due (before the sample's SENSORS, so the
  // firmware holds it when the sample arrives): tagged, logged, published.
  bool publish_preview(std::int64_t k, std::int64_t utime) {
    if (!session_.preview_frame(k, utime, out_.preview_msg)) return true;
    const int np = damperctl_msgs_road_preview_t_encode(out_.preview.data(), 0, static_cast<int>(out_.preview.size()),
                                                        &out_.preview_msg);
    if (np < 0 || run_auth_sign(&auth_, out_.preview.data(), static_cast<std::size_t>(np)) != 0) return false;
    if (log_) log_->write(log_ts_, "ROAD_PREVIEW", out_.preview.data(), static_cast<std::size_t>(np));
    return lcm_publish(lcm_, "ROAD_PREVIEW", out_.preview.data(), static_cast<unsigned>(np)) == 0;
  }

  // Truth then sensors at t_k (the road preview first). Returns false if LCM refused to publish.
  bool publish(std::int64_t k, std::int64_t sensor_utime) {
    const double c0 = monotonic_s();
    if (session_.has_preview() && !publish_preview(k, sensor_utime)) return false;
    session_.observe(k, sample_, y_);
    session_.fill_truth(k, sample_, out_.truth_msg);
    session_.fill_sensors(k, sensor_utime, y_, out_.sensor_msg);
    const int nt = damperctl_msgs_plant_truth_t_encode(out_.truth.data(), 0, static_cast<int>(out_.truth.size()),
                                                       &out_.truth_msg);
    const int ns = damperctl_msgs_sensor_sample_t_encode(out_.sensors.data(), 0,
                                                         static_cast<int>(out_.sensors.size()), &out_.sensor_msg);
    if (nt < 0 || ns < 0) return false;
    if (run_auth_sign(&auth_, out_.sensors.data(), static_cast<std::size_t>(ns)) != 0) return false;
    sensors_len_ = ns;
    current_sample_ = k;
    compute_s_ += monotonic_s() - c0;
    if (log_) {
      if (k % truth_decimation_ == 0) log_->write(log_ts_, "TRUTH", out_.truth.data(), static_cast<std::size_t>(nt));
      if (periods_) periods_->sample(out_.sensor_msg, out_.truth_msg);
      else log_->write(log_ts_, "SENSORS", out_.sensors.data(), static_cast<std::size_t>(ns));
    }
    if (lcm_publish(lcm_, "TRUTH", out_.truth.data(), static_cast<unsigned>(nt)) != 0) return false;
    sent_at_ = monotonic_s();  // the round trip is measured from here
    inbox_.sent(k);
    return lcm_publish(lcm_, "SENSORS", out_.sensors.data(), static_cast<unsigned>(ns)) == 0;
  }

  void progress(std::int64_t k, const RunSummary& s, double wall0) {
    if (!opt_.progress) return;
    const std::int64_t every = std::llround(10.0 / session_.period_s());  // 10 s simulated
    if (k == 0 || every < 1 || k % every != 0) return;
    const double t = session_.time_of(k);
    std::fprintf(stderr, "%s: t = %.0f / %.0f s, commands missing %lld, %.2fx real time", kProgram, t,
                 session_.duration_s(), static_cast<long long>(s.commands_missing), t / (monotonic_s() - wall0));
    if (opt_.mode == RunMode::lockstep) {
      const double pct = 100.0 * static_cast<double>(resent_) / static_cast<double>(k);
      if (pct > 0.1) std::fprintf(stderr, ", re-sent %.1f %% of samples", pct);
      if (rto_.measured())
        std::fprintf(stderr, ", round trip %.3f ms (RTO %.3f ms)", 1e3 * rto_.srtt(), 1e3 * rto_.rto());
    }
    std::fprintf(stderr, "\n");
  }

  // docs/INTERFACES.md, "Lockstep protocol": every sample gets its command (re-sent while
  // late), so a lost datagram costs time, never a step with the wrong force.
  int lockstep(RunSummary& s) {
    const std::int64_t n = session_.steps();
    const double wall0 = monotonic_s();
    for (std::int64_t k = 0; k < n; ++k) {
      if (g_stop) return kExitInterrupted;
      inbox_.wanted_seq = k;
      inbox_.matched = false;
      log_ts_ = session_.utime_of(k);
      if (!publish(k, session_.utime_of(k))) return publish_failed();
      if (!await(&inbox_.matched, sent_at_, true)) {
        if (g_stop) return kExitInterrupted;
        explain_dead("COMMANDS", k);
        s.steps = k;
        s.sim_step_us = k > 0 ? 1e6 * compute_s_ / static_cast<double>(k) : -1.0;
        return kExitFirmwareStopped;
      }
      if (!session_.hold(inbox_.latest)) ++s.commands_invalid;  // keeps the last force
      const double c1 = monotonic_s();
      session_.advance(k);
      compute_s_ += monotonic_s() - c1;
      s.steps = k + 1;
      progress(k + 1, s, wall0);
      pace(k + 1, wall0);
    }
    s.sim_step_us = 1e6 * compute_s_ / static_cast<double>(n);
    if (periods_) periods_->flush(log_ts_);  // before the final status: event times stay in order
    if (log_) {
      // End of run: the firmware's status after the last sample belongs in the log. Asked for
      // by publishing the last sample again (the firmware answers a repeated sample with the
      // same command, ignored here, and a status).
      inbox_.wanted_seq = -2;  // nothing more is held
      log_ts_ = session_.utime_of(n);
      final_seq_ = n - 1;
      if (!final_status_ && !await(&final_status_, monotonic_s(), false)) {
        if (g_stop) return kExitInterrupted;
        explain_dead("CONTROLLER_STATUS after the last sample", n - 1);
        return kExitFirmwareStopped;
      }
    }
    return kExitOk;
  }

  int realtime(RunSummary& s) {
    const std::int64_t n = session_.steps();
    const double period = session_.period_s();
    prctl(PR_SET_TIMERSLACK, 1000UL);  // [ns] default slack is 50 us, 5 % of a period
    const double wall0 = monotonic_s();
    double deadline = wall0;
    s.deadline_overruns = 0;
    rt_latency_reset(&latency_);
    for (std::int64_t k = 0; k < n; ++k) {
      if (g_stop) return kExitInterrupted;
      if (!publish(k, wall_utime())) return publish_failed();
      deadline += period;
      double woke = monotonic_s();
      while (!g_stop && woke < deadline) {
        handle_one_until(lcm_, fd_, deadline);
        woke = monotonic_s();
      }
      // The most recent command, whatever sample it answers, acts over this period.
      if (inbox_.fresh) {
        inbox_.fresh = false;
        if (!session_.hold(inbox_.latest)) ++s.commands_invalid;
      } else {
        ++s.commands_missing;
      }
      rt_latency_add(&latency_, std::llround(1e9 * (woke - deadline)));
      session_.advance(k);
      // Woken or finished more than half a period late. The schedule stays absolute: after a
      // stall the plant catches up (simulated time keeps pace with the wall clock).
      if (monotonic_s() > deadline + 0.5 * period) ++s.deadline_overruns;
      s.steps = k + 1;
      progress(k + 1, s, wall0);
    }
    return kExitOk;
  }

  // --max-speed F: keep lockstep at most F times faster than real time (0 = unlimited), so an
  // lcm-logger on the same bus keeps every message (its subscription queue is bounded). Sleeps
  // only when more than 2 ms ahead: this VM's sleeps are coarse.
  void pace(std::int64_t steps_done, double wall0) {
    if (max_speed_ <= 0.0) return;
    const double ahead = session_.time_of(steps_done) / max_speed_ - (monotonic_s() - wall0);
    if (ahead > 2e-3) {
      struct timespec ts;
      ts.tv_sec = static_cast<time_t>(ahead);
      ts.tv_nsec = static_cast<long>((ahead - static_cast<double>(ts.tv_sec)) * 1e9);
      nanosleep(&ts, nullptr);
    }
  }

 public:
  double max_speed_ = 0.0;
  run_auth_t auth_{};  // the run's key (--auth-key-file); unkeyed: keyed == false
  rt_latency_t latency_{};  // realtime: how late each period's deadline was met

 private:
  int publish_failed() {
    std::fprintf(stderr, "%s: LCM publish failed on %s (multicast route? ip route add 224.0.0.0/4 dev lo)\n",
                 kProgram, opt_.lcm_url.c_str());
    return kExitLcm;
  }

  const SimOptions& opt_;
  SimSession& session_;
  lcm_t* lcm_;
  int fd_;
  double compute_s_ = 0.0;  // [s] plant, sensors and encoding, without LCM calls
  LogWriter* log_;
  PeriodLog* periods_;           // lockstep log in PERIODS blocks (nullptr: per-period events)
  int truth_decimation_;         // log the TRUTH of every N-th period
  std::int64_t log_ts_ = 0;      // [us] simulated time: the timestamp of the events logged now
  int sensors_len_ = 0;          // encoded length of the current SENSORS (re-sent as is)
  std::int64_t resent_ = 0;
  double sent_at_ = 0.0;         // [s] monotonic: the current sample's SENSORS was published
  RtoEstimator rto_;             // lockstep re-send timeout
  LossEstimator loss_;           // lockstep: unanswered sends
  RttHistogram rtt_hist_;        // lockstep: the measured round trips
  std::int64_t duplicates_seen_ = 0;  // inbox_.duplicates taken into rto_ and loss_
  double dead_wait_s_ = 0.0;     // firmware dead: how long, how many sends, how many needed
  int dead_timeouts_ = 0, dead_need_ = 0;
  bool ready_ = false;           // a CONTROLLER_STATUS was heard
  std::int64_t final_seq_ = -3;  // end of run: a status with this last_sample_seq ends it
  bool final_status_ = false;
  CommandInbox inbox_;
  std::int64_t current_sample_ = -1;  // the sample whose SENSORS out_ holds
  std::int64_t status_seq_ = -1;      // keyed: seq of the newest CONTROLLER_STATUS taken
  std::int64_t status_forged_ = 0, status_replayed_ = 0;
  unsigned char rx_scratch_[1024] = {};  // keyed: a received message, verified in place
  Outbox out_;
  PlantSample sample_;
  float y_[kMaxSensors] = {};
};

}  // namespace

int main(int argc, char** argv) {
  SimOptions opt;
  long long cpu = -1, rt_priority = RT_DEFAULT_PRIORITY;
  double max_speed = 0.0;
  std::string latency_json;
  RtoConfig rto_cfg;
  std::string log_path, run_info_path, auth_key_file;
  long long block_periods = 100, truth_decimation = 1;
  try {
    parse_sim_options(argc, argv, opt, [&](const std::string& o, ArgCursor& args) {
      if (o == "--max-speed") {
        max_speed = parse_number(o, args.value(o));
        if (!(max_speed >= 0.0)) throw UsageError("option --max-speed: must be >= 0 (0 = unlimited)");
        return true;
      }
      if (o == "--rt-priority") {
        rt_priority = parse_integer(o, args.value(o));
        if (rt_priority < 0 || rt_priority > 99) throw UsageError("option --rt-priority: expected 0..99");
        return true;
      }
      if (o == "--latency-json") {
        latency_json = args.value(o);
        if (latency_json.empty()) throw UsageError("option --latency-json: empty file name");
        return true;
      }
      if (o == "--resend-ms" || o == "--resend-max-ms") {
        const double ms = parse_number(o, args.value(o));
        if (!(ms >= 0.01 && ms <= 60000.0)) throw UsageError("option " + o + ": must be 0.01..60000 [ms]");
        if (o == "--resend-ms") rto_cfg.initial_s = rto_cfg.min_s = 1e-3 * ms;
        else rto_cfg.max_s = 1e-3 * ms;
        return true;
      }
      if (o == "--log") {
        log_path = args.value(o);
        return true;
      }
      if (o == "--log-block-periods") {
        block_periods = parse_integer(o, args.value(o));
        if (block_periods < 0 || block_periods > kMaxBlockPeriods)
          throw UsageError("option --log-block-periods: must be 0.." + std::to_string(kMaxBlockPeriods));
        return true;
      }
      if (o == "--truth-decimation") {
        truth_decimation = parse_integer(o, args.value(o));
        if (truth_decimation < 1 || truth_decimation > 1000000)
          throw UsageError("option --truth-decimation: must be 1..1000000");
        return true;
      }
      if (o == "--run-info") {
        run_info_path = args.value(o);
        return true;
      }
      if (o == "--auth-key-file") {
        auth_key_file = args.value(o);
        if (auth_key_file.empty()) throw UsageError("option --auth-key-file: empty file name");
        return true;
      }
      if (o != "--cpu") return false;
      cpu = parse_integer(o, args.value(o));
      if (cpu < 0 || cpu >= CPU_SETSIZE) throw UsageError("option --cpu: must be a CPU number >= 0");
      return true;
    });
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return kExitUsage;
  }
  if (opt.help) {
    usage();
    return kExitOk;
  }
  std::vector<unsigned char> run_info;
  run_auth_t auth;
  run_auth_none(&auth);
  try {
    if (!auth_key_file.empty()) {
      std::uint8_t secret[KEY_FILE_BYTES];
      const char* bad = key_file_read(auth_key_file.c_str(), secret);
      if (bad) throw UsageError("option --auth-key-file: '" + auth_key_file + "' " + bad);
      run_auth_init(&auth, secret);
      std::memset(secret, 0, sizeof secret);
    }
    if (rto_cfg.max_s < rto_cfg.min_s)
      throw UsageError("option --resend-max-ms: below --resend-ms (the RTO's ceiling under its floor)");
    if (!log_path.empty() && opt.mode != RunMode::lockstep)
      throw UsageError("option --log: lockstep only (real-time runs are recorded from the bus: damperctl-logger)");
    if (!run_info_path.empty()) {
      if (log_path.empty()) throw UsageError("option --run-info: only with --log");
      FILE* f = std::fopen(run_info_path.c_str(), "rb");
      if (!f) throw UsageError("option --run-info: cannot read '" + run_info_path + "'");
      unsigned char buf[65536];
      std::size_t got;
      while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) {
        run_info.insert(run_info.end(), buf, buf + got);
        if (run_info.size() > (64u << 20)) break;
      }
      std::fclose(f);
      damperctl_msgs_run_info_t ri;
      if (run_info.size() > (64u << 20) ||
          damperctl_msgs_run_info_t_decode(run_info.data(), 0, static_cast<int>(run_info.size()), &ri) !=
              static_cast<int>(run_info.size()))
        throw UsageError("option --run-info: '" + run_info_path + "' is not one encoded run_info_t");
      damperctl_msgs_run_info_t_decode_cleanup(&ri);
      if (!dc_crc32c_ok(run_info.data(), run_info.size()))
        throw UsageError("option --run-info: '" + run_info_path + "': its crc32c does not match its bytes");
    }
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return kExitUsage;
  }

  std::unique_ptr<SimSession> session;
  try {
    session = std::make_unique<SimSession>(opt);
  } catch (const PlantFileError& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return kExitUsage;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return kExitUsage;
  }

  try {
    if (!opt.dump_road_path.empty()) {
      dump_road(opt, *session);
      return kExitOk;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return kExitRuntime;
  }

  // Before lcm_create: LCM's receive thread inherits the CPU.
  if (cpu >= 0 && !pin_to_cpu(static_cast<int>(cpu))) {
    std::fprintf(stderr, "%s: option --cpu: cannot pin to CPU %lld\n", kProgram, cpu);
    return kExitUsage;
  }
  // Before lcm_create as well: LCM's receive thread inherits the policy.
  rt_setup_t rt{};
  const bool want_rt = opt.mode == RunMode::realtime && rt_priority > 0;
  if (want_rt) {
    rt_setup(static_cast<int>(rt_priority), 256u * 1024u, &rt);
    rt_describe(kProgram, &rt, stderr);
  }
  lcm_t* lcm = open_lcm_or_explain(kProgram, opt.lcm_url.c_str());
  if (!lcm) return kExitLcm;
  std::unique_ptr<LogWriter> log;
  if (!log_path.empty()) {
    try {
      log = std::make_unique<LogWriter>(log_path);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
      lcm_destroy(lcm);
      return kExitRuntime;
    }
  }

  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;  // no SA_RESTART: a blocked ppoll returns at once
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  std::unique_ptr<PeriodLog> periods;
  if (log && block_periods > 0) periods = std::make_unique<PeriodLog>(*log, static_cast<int>(block_periods));

  RunSummary summary;
  int rc;
  {
    LcmRun run(opt, *session, lcm, log.get(), periods.get(), static_cast<int>(truth_decimation), rto_cfg);
    run.max_speed_ = max_speed;
    run.auth_ = auth;
    rc = run.run(summary, run_info);
    if (opt.mode == RunMode::realtime && !latency_json.empty()) {
      FILE* f = std::fopen(latency_json.c_str(), "w");
      if (!f) {
        std::fprintf(stderr, "%s: --latency-json: cannot write '%s'\n", kProgram, latency_json.c_str());
        if (rc == kExitOk) rc = kExitRuntime;
      } else {
        std::fprintf(f,
                     "{\"program\": \"%s\", \"sched_fifo\": %s, \"mlockall\": %s, \"rt_priority\": %d, "
                     "\"rt_note\": \"%s\", \"steps\": %lld, \"overruns\": %lld, \"commands_missing\": %lld, "
                     "\"wakeup_latency_us\": ",
                     kProgram, rt.fifo ? "true" : "false", rt.locked ? "true" : "false", want_rt ? rt.priority : 0,
                     want_rt ? rt.note : "not asked", static_cast<long long>(summary.steps),
                     static_cast<long long>(summary.deadline_overruns),
                     static_cast<long long>(summary.commands_missing));
        rt_latency_write_json(f, &run.latency_);
        std::fprintf(f, "}\n");
        std::fclose(f);
      }
    }
  }
  lcm_destroy(lcm);
  if (log && !log->close()) {
    std::fprintf(stderr, "%s: --log: error writing '%s'\n", kProgram, log_path.c_str());
    if (rc == kExitOk) rc = kExitRuntime;
  }
  if (rc == kExitLcm && summary.steps == 0 && summary.wall_s == 0.0) return rc;
  print_summary(kProgram, summary);
  if (!opt.summary_json_path.empty()) {
    try {
      write_summary_json(opt.summary_json_path, summary);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
      if (rc == kExitOk) rc = kExitRuntime;
    }
  }
  return rc;
}
