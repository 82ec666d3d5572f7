// The simulator's own run log (docs/INTERFACES.md, "Lockstep protocol", "Run log"): an LCM log
// file (lcm_eventlog_*: lcm-logplayer, lcm-spy and lcm.EventLog read it) written by a second
// thread, so a disk stall never holds up the lockstep loop (the firmware would call the
// simulator dead after its peer timeout). Event timestamps are whatever the caller gives: the
// simulator gives simulated time [us].
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <lcm/eventlog.h>

namespace damperctl::sim {

class LogWriter {
 public:
  explicit LogWriter(const std::string& path);  // throws std::runtime_error naming the file
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  // Copies channel and data into the queue (never blocks on the disk).
  void write(std::int64_t timestamp_us, const char* channel, const void* data, std::size_t len);
  // Writes what is queued, closes the file. Returns false if any write failed. Idempotent.
  bool close();
  std::int64_t events_queued() const { return queued_; }

 private:
  void run();

  lcm_eventlog_t* log_ = nullptr;
  std::string path_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::vector<unsigned char> front_;  // records: int64 ts, uint32 channel len, uint32 data len, bytes
  bool done_ = false;
  bool failed_ = false;
  bool closed_ = false;
  std::int64_t queued_ = 0;
  std::thread thread_;
};

}  // namespace damperctl::sim
