// damperctl-lcm-pingpong: the LCM round trip on this machine, with messages of the SIL loop's
// sizes (a sensor_sample_t out on PING, an actuator_command_t back on PONG).
//   --role echo [--count N]                    answer every PING on PONG (until N answers or SIGTERM)
//   --role ping --count N [--json FILE]        N timed round trips, median and p99
//   --cpu N                                    pin to one CPU (see lcm_util.hpp pin_to_cpu)
#include <signal.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "lcm_util.hpp"

extern "C" {
#include "damperctl_msgs_actuator_command_t.h"
#include "damperctl_msgs_sensor_sample_t.h"
}

using damperctl::sim::handle_one_until;
using damperctl::sim::mono_now_s;

namespace {

constexpr const char* kProgram = "damperctl-lcm-pingpong";
volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct Echo {
  lcm_t* lcm = nullptr;
  long long answered = 0;
  unsigned char buf[256] = {};
};

void on_ping(const lcm_recv_buf_t* rbuf, const char*, void* user) {
  auto* e = static_cast<Echo*>(user);
  damperctl_msgs_sensor_sample_t s;
  if (damperctl_msgs_sensor_sample_t_decode(rbuf->data, 0, static_cast<int>(rbuf->data_size), &s) < 0) return;
  // What a firmware answers: a command for this sample.
  damperctl_msgs_actuator_command_t c{};
  c.utime = s.utime;
  c.seq = e->answered;
  c.sample_seq = s.seq;
  c.n_u = 1;
  c.force[0] = s.n_y > 0 ? s.y[0] : 0.0f;
  const int n = damperctl_msgs_actuator_command_t_encode(e->buf, 0, sizeof e->buf, &c);
  if (n > 0) lcm_publish(e->lcm, "PONG", e->buf, static_cast<unsigned>(n));
  ++e->answered;
}

struct Ping {
  long long wanted = 0;
  bool got = false;
};

void on_pong(const lcm_recv_buf_t* rbuf, const char*, void* user) {
  auto* p = static_cast<Ping*>(user);
  damperctl_msgs_actuator_command_t c;
  if (damperctl_msgs_actuator_command_t_decode(rbuf->data, 0, static_cast<int>(rbuf->data_size), &c) < 0) return;
  if (c.sample_seq == p->wanted) p->got = true;
}

[[noreturn]] void usage_error(const std::string& msg) {
  std::fprintf(stderr, "%s: %s\nusage: %s --role echo|ping [--lcm-url URL] [--count N] [--warmup N]\n"
               "       [--timeout-ms MS] [--wait-ms MS] [--json FILE] [--cpu N]\n", kProgram, msg.c_str(), kProgram);
  std::exit(2);
}

long long to_int(const std::string& opt, const char* v) {
  char* end = nullptr;
  const long long n = std::strtoll(v, &end, 10);
  if (*v == '\0' || *end != '\0' || n < 0) usage_error("option " + opt + ": '" + v + "' is not a count >= 0");
  return n;
}

double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return NAN;
  const double pos = p * static_cast<double>(sorted.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const double frac = pos - static_cast<double>(i);
  return i + 1 < sorted.size() ? sorted[i] * (1.0 - frac) + sorted[i + 1] * frac : sorted[i];
}

}  // namespace

int main(int argc, char** argv) {
  std::string role, url = damperctl::sim::kDefaultLcmUrl, json_path;
  long long count = -1, warmup = 200, timeout_ms = 1000, wait_ms = 5000, cpu = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto val = [&]() -> const char* {
      if (i + 1 >= argc) usage_error("option " + a + " needs a value");
      return argv[++i];
    };
    if (a == "--role") role = val();
    else if (a == "--lcm-url") url = val();
    else if (a == "--count") count = to_int(a, val());
    else if (a == "--warmup") warmup = to_int(a, val());
    else if (a == "--timeout-ms") timeout_ms = to_int(a, val());
    else if (a == "--wait-ms") wait_ms = to_int(a, val());
    else if (a == "--json") json_path = val();
    else if (a == "--cpu") cpu = to_int(a, val());
    else if (a == "--help") {
      std::printf("usage: %s --role echo|ping [--lcm-url URL] [--count N] [--warmup N (200)]\n"
                  "  [--timeout-ms MS (1000)] [--wait-ms MS (5000, ping: wait for the echo)] [--json FILE]\n"
                  "  [--cpu N (pin to CPU N; pin both ends to the same CPU to measure the co-located case)]\n",
                  kProgram);
      return 0;
    } else usage_error("unknown option '" + a + "'");
  }
  if (role != "echo" && role != "ping") usage_error("option --role: expected echo or ping, got '" + role + "'");

  if (cpu >= 0 && !damperctl::sim::pin_to_cpu(static_cast<int>(cpu))) {
    std::fprintf(stderr, "%s: option --cpu: cannot pin to CPU %lld\n", kProgram, cpu);
    return 2;
  }
  lcm_t* lcm = damperctl::sim::open_lcm_or_explain(kProgram, url.c_str());
  if (!lcm) return 3;
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  const int fd = lcm_get_fileno(lcm);

  if (role == "echo") {
    Echo e;
    e.lcm = lcm;
    lcm_subscribe(lcm, "PING", on_ping, &e);
    while (!g_stop && (count < 0 || e.answered < count)) handle_one_until(lcm, fd, mono_now_s() + 0.5);
    std::fprintf(stderr, "%s: echo answered %lld\n", kProgram, e.answered);
    lcm_destroy(lcm);
    return 0;
  }

  if (count < 0) count = 10000;
  Ping p;
  lcm_subscribe(lcm, "PONG", on_pong, &p);
  damperctl_msgs_sensor_sample_t s{};
  s.n_y = 8;
  for (int i = 0; i < 8; ++i) s.y[i] = 0.1f * static_cast<float>(i);
  unsigned char buf[256];
  auto send = [&](long long seq) {
    s.seq = seq;
    s.utime = seq * 1000;
    const int n = damperctl_msgs_sensor_sample_t_encode(buf, 0, sizeof buf, &s);
    return n > 0 && lcm_publish(lcm, "PING", buf, static_cast<unsigned>(n)) == 0;
  };

  // Handshake: negative seqs every 10 ms until the echo answers one.
  const double ready_deadline = mono_now_s() + 1e-3 * static_cast<double>(wait_ms);
  bool ready = false;
  for (long long h = 1; !ready && !g_stop && mono_now_s() < ready_deadline; ++h) {
    p.wanted = -h;
    p.got = false;
    if (!send(-h)) break;
    const double d = mono_now_s() + 0.01;
    while (!p.got && handle_one_until(lcm, fd, d)) {
    }
    ready = p.got;
  }
  if (!ready) {
    std::fprintf(stderr, "%s: no echo on %s within %lld ms\n", kProgram, url.c_str(), wait_ms);
    lcm_destroy(lcm);
    return 3;
  }

  std::vector<double> rtt_us;
  rtt_us.reserve(static_cast<std::size_t>(count));
  long long lost = 0;
  for (long long i = 0; i < warmup + count && !g_stop; ++i) {
    p.wanted = i;
    p.got = false;
    const double t0 = mono_now_s();
    if (!send(i)) {
      std::fprintf(stderr, "%s: publish failed\n", kProgram);
      return 3;
    }
    const double deadline = t0 + 1e-3 * static_cast<double>(timeout_ms);
    while (!p.got && handle_one_until(lcm, fd, deadline)) {
    }
    const double t1 = mono_now_s();
    if (!p.got) ++lost;
    else if (i >= warmup) rtt_us.push_back(1e6 * (t1 - t0));
  }
  lcm_destroy(lcm);
  std::sort(rtt_us.begin(), rtt_us.end());
  double mean = 0.0;
  for (double v : rtt_us) mean += v;
  mean = rtt_us.empty() ? NAN : mean / static_cast<double>(rtt_us.size());
  const double median = percentile(rtt_us, 0.5), p99 = percentile(rtt_us, 0.99);
  const double mn = rtt_us.empty() ? NAN : rtt_us.front(), mx = rtt_us.empty() ? NAN : rtt_us.back();
  std::printf("lcm round trip over %s: median %.1f us, p99 %.1f us, mean %.1f us, min %.1f us, max %.1f us "
              "(%zu timed, %lld lost)\n", url.c_str(), median, p99, mean, mn, mx, rtt_us.size(), lost);
  if (!json_path.empty()) {
    FILE* f = std::fopen(json_path.c_str(), "w");
    if (!f) {
      std::fprintf(stderr, "%s: cannot write '%s'\n", kProgram, json_path.c_str());
      return 1;
    }
    auto num = [](double v) {  // JSON has no NaN
      char b[32];
      if (std::isfinite(v)) std::snprintf(b, sizeof b, "%.3f", v);
      else std::snprintf(b, sizeof b, "null");
      return std::string(b);
    };
    std::fprintf(f, "{\"lcm_roundtrip_us\": %s, \"p99_us\": %s, \"mean_us\": %s, \"min_us\": %s, "
                 "\"max_us\": %s, \"count\": %zu, \"lost\": %lld}\n", num(median).c_str(), num(p99).c_str(),
                 num(mean).c_str(), num(mn).c_str(), num(mx).c_str(), rtt_us.size(), lost);
    std::fclose(f);
  }
  return rtt_us.empty() ? 1 : 0;
}
