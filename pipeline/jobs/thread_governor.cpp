#include "pipeline/jobs/thread_governor.h"

#include <omp.h>

#include <algorithm>

namespace drape {

ThreadGovernor::ThreadGovernor(int most) : most_(std::max(1, most)), current_(most_) {}

ThreadGovernor::~ThreadGovernor() {
  if (most_ > 1) omp_set_num_threads(most_);
}

int ThreadGovernor::begin_frame() {
  if (most_ == 1) return 1;
  const auto slot = [](int threads) { return threads == 1 ? 0 : 1; };
  // the faster count (the most until both are measured), the other one as a probe
  const int best = per_step_s_[0] >= 0 && per_step_s_[1] >= 0 && per_step_s_[0] < kMargin * per_step_s_[1] ? 1 : most_;
  const int other = best == 1 ? most_ : 1;
  // after a probe: probe again sooner where it changed the choice, later where not
  if (best_before_probe_ != 0) {
    probe_every_ = best == best_before_probe_ ? std::min<std::int64_t>(2 * probe_every_, kMaxProbeFrames) : kProbeFrames;
    best_before_probe_ = 0;
  }
  const bool probe = per_step_s_[slot(other)] < 0 ? since_probe_ >= 1 : since_probe_ >= probe_every_;
  current_ = probe ? other : best;
  since_probe_ = probe ? 0 : since_probe_ + 1;
  if (probe) best_before_probe_ = best;
  omp_set_num_threads(current_);
  return current_;
}

void ThreadGovernor::end_frame(double wall_s, std::int64_t steps) {
  if (most_ == 1 || steps <= 0) return;
  const int k = current_ == 1 ? 0 : 1;
  ++frames_[static_cast<std::size_t>(k)];
  const double per_step = wall_s / static_cast<double>(steps);
  double& avg = per_step_s_[static_cast<std::size_t>(k)];
  avg = avg < 0 ? per_step : 0.5 * (avg + per_step);
}

}  // namespace drape
