// The lockstep run log's period blocks (lcmtypes/period_block_t.lcm, docs/LCM_TOOLS.md "Run
// logs"): the simulator collects what each period carried (the sample it sent, the command that
// answered it, the plant outputs) and writes one PERIODS event per block instead of three
// events per period. Storage is reserved once; the loop never allocates.
#pragma once

#include <cstdint>
#include <vector>

#include "damperctl_msgs_actuator_command_t.h"
#include "damperctl_msgs_period_block_t.h"
#include "damperctl_msgs_plant_truth_t.h"
#include "damperctl_msgs_sensor_sample_t.h"
#include "log_writer.hpp"

namespace damperctl::sim {

constexpr int kMaxBlockPeriods = 10000;  // period_block_t.n [@range 1, 10000]

class PeriodLog {
 public:
  // block_periods in 1..kMaxBlockPeriods (throws std::invalid_argument otherwise).
  PeriodLog(LogWriter& log, int block_periods);

  // The sample of a new period (with its truth) was published. A period still waiting for its
  // answer is kept as unanswered.
  void sample(const damperctl_msgs_sensor_sample_t& s, const damperctl_msgs_plant_truth_t& t);
  // The answer to the newest period; writes the block when it is full (event time: now_us).
  void command(const damperctl_msgs_actuator_command_t& c, std::int64_t now_us);
  // Writes the periods collected so far (end of run, or a run cut short). No-op when empty.
  void flush(std::int64_t now_us);
  std::int64_t blocks_written() const { return blocks_; }

 private:
  struct Row {
    std::int64_t sample_utime, command_seq, command_utime;
    std::int8_t mode, n_u;
    float y[8], force[4], voltage[4], z[16], road[4], force_applied[4], power[4];
  };
  LogWriter& log_;
  int capacity_;
  std::vector<Row> rows_;
  std::int64_t first_seq_ = 0;
  std::int8_t n_y_ = 0, n_z_ = 0, n_r_ = 0, n_u_ = 0;
  // encode scratch: column arrays and row pointers for lcm-gen's C struct
  std::vector<std::int64_t> sample_utime_, command_seq_, command_utime_;
  std::vector<std::int8_t> mode_, command_n_u_;
  std::vector<float*> y_, force_, voltage_, z_, road_, force_applied_, power_;
  std::vector<unsigned char> buffer_;
  std::int64_t blocks_ = 0;
};

}  // namespace damperctl::sim
