// Progress lines on stderr for long stages: frames, simulated time, rate, ETA.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace drape {

/// Prints at most one line every `interval_s` (rewritten in place on a terminal),
/// nothing when quiet.
class Progress {
 public:
  /// simulated: report simulated time and steps per second (the simulate stage); else
  /// frames per second.
  Progress(std::string stage, std::int64_t total_frames, bool quiet, double interval_s = 1.0,
           bool simulated = true);
  /// Counting `unit`s ("job") instead of frames (not simulated).
  Progress(std::string stage, std::int64_t total, bool quiet, double interval_s, bool simulated, std::string unit);
  /// Reports frame `done` of the total at simulated time t_s after `steps` steps.
  void update(std::int64_t done, double t_s, std::int64_t steps);
  /// Ends the line and prints the stage's one-line summary.
  void finish(std::int64_t done, double t_s, std::int64_t steps);
  double elapsed_s() const;
  /// A stage resumed after `done` frames and `steps` steps of an earlier run: rates and
  /// the ETA count only what this run does.
  void resume_from(std::int64_t done, std::int64_t steps) {
    base_done_ = done;
    base_steps_ = steps;
  }
  /// Ends a progress line rewritten in place, before another line is printed.
  void end_line();

 private:
  std::string stage_;
  std::int64_t total_;
  bool quiet_, tty_, simulated_;
  double interval_s_;
  std::chrono::steady_clock::time_point start_, last_;
  bool printed_ = false;
  std::string unit_ = "frame";
  std::int64_t base_done_ = 0, base_steps_ = 0;
};

}  // namespace drape
