// ThreadGovernor: how many OpenMP threads the simulation's next frame runs on, chosen by
// measuring. Two threads gain about 1.4x on an idle 2-core machine, but beside another
// busy process every barrier waits for the thread whose core that process holds, and two
// threads then take 2.4x as long as one (docs/solvers.md, "Threads"). The results never
// depend on the thread count (fixed chunks, sums in a fixed order), so the count may
// change from frame to frame.
#pragma once

#include <array>
#include <cstdint>

namespace drape {

/// Runs each frame on the thread count (1 or the most allowed) whose recent frames took
/// the least wall time per step (one thread only where it was kMargin faster), and now
/// and then one frame on the other count: kProbeFrames frames after a probe that changed
/// the choice, twice as long after each one that did not (at most kMaxProbeFrames), so a
/// probe on the slow count costs little and a change of load is still noticed.
class ThreadGovernor {
 public:
  static constexpr int kProbeFrames = 8, kMaxProbeFrames = 64;
  /// one thread is chosen only where it was this much faster a step than the most
  static constexpr double kMargin = 0.9;
  /// most: the threads allowed (omp_get_max_threads() before the run); 1 turns it off.
  explicit ThreadGovernor(int most);
  /// Sets the most threads again for whatever runs next.
  ~ThreadGovernor();
  ThreadGovernor(const ThreadGovernor&) = delete;
  ThreadGovernor& operator=(const ThreadGovernor&) = delete;
  /// The count for the next frame (also set with omp_set_num_threads).
  int begin_frame();
  /// The frame just run took wall_s for `steps` steps.
  void end_frame(double wall_s, std::int64_t steps);
  int most() const { return most_; }
  /// Frames run on one thread and on the most.
  std::int64_t frames_on(int threads) const { return frames_[threads == 1 ? 0 : 1]; }

 private:
  int most_;
  int current_ = 0;                          // the count of the frame running
  std::array<double, 2> per_step_s_{-1, -1};  // an average of recent frames, -1 none yet
  std::array<std::int64_t, 2> frames_{0, 0};
  std::int64_t since_probe_ = 0, probe_every_ = kProbeFrames;
  int best_before_probe_ = 0;  // the choice before the probe running, 0 none
};

}  // namespace drape
