// Small LCM helpers shared by damperctl-sim and damperctl-lcm-pingpong.
#pragma once

#include <poll.h>
#include <sched.h>
#include <time.h>

#include <cstdio>

#include <lcm/lcm.h>

namespace damperctl::sim {

constexpr const char* kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0";

// Opens LCM or explains the usual cause (no multicast route on the loopback).
inline lcm_t* open_lcm_or_explain(const char* program, const char* url) {
  lcm_t* lcm = lcm_create(url);
  if (!lcm)
    std::fprintf(stderr,
                 "%s: cannot open LCM on '%s'. Usually the loopback has no multicast route; as root:\n"
                 "  ip route add 224.0.0.0/4 dev lo\n"
                 "or run inside a private network namespace (scripts/netns-run).\n",
                 program, url);
  return lcm;
}

// Pins the calling thread, and the threads it creates later (LCM's receive thread), to one CPU.
// On a VM a wake-up across CPUs costs an inter-processor interrupt (tens of us); with the
// simulator and the firmware on the same CPU an LCM round trip is several times faster.
inline bool pin_to_cpu(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return sched_setaffinity(0, sizeof set, &set) == 0;
}

inline double mono_now_s() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Waits until LCM has a message (then dispatches exactly one) or until `deadline_s`
// (CLOCK_MONOTONIC). Returns false on timeout or interruption (EINTR).
inline bool handle_one_until(lcm_t* lcm, int fd, double deadline_s) {
  const double remaining = deadline_s - mono_now_s();
  if (remaining <= 0.0) {
    // Deadline passed: still take a message that is already waiting.
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 0) <= 0) return false;
    return lcm_handle(lcm) == 0;
  }
  timespec ts;
  ts.tv_sec = static_cast<time_t>(remaining);
  ts.tv_nsec = static_cast<long>((remaining - static_cast<double>(ts.tv_sec)) * 1e9);
  pollfd p{fd, POLLIN, 0};
  const int rc = ppoll(&p, 1, &ts, nullptr);
  if (rc <= 0) return false;
  return lcm_handle(lcm) == 0;
}

}  // namespace damperctl::sim
