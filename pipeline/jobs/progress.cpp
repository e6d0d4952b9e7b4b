#include "pipeline/jobs/progress.h"

#include <unistd.h>

#include <cstdio>

namespace drape {

Progress::Progress(std::string stage, std::int64_t total_frames, bool quiet, double interval_s, bool simulated,
                   std::string unit)
    : Progress(std::move(stage), total_frames, quiet, interval_s, simulated) {
  unit_ = std::move(unit);
}

Progress::Progress(std::string stage, std::int64_t total_frames, bool quiet, double interval_s,
                   bool simulated)
    : stage_(std::move(stage)),
      total_(total_frames),
      quiet_(quiet),
      tty_(::isatty(STDERR_FILENO) != 0),
      simulated_(simulated),
      interval_s_(interval_s),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

double Progress::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::update(std::int64_t done, double t_s, std::int64_t steps) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  if (std::chrono::duration<double>(now - last_).count() < interval_s_) return;
  last_ = now;
  const double el = elapsed_s();
  const std::int64_t here = done - base_done_;
  const double eta = here > 0 ? el * double(total_ - done) / double(here) : 0.0;
  steps -= base_steps_;
  if (simulated_)
    std::fprintf(stderr, "%s%s: frame %lld/%lld  t = %.3f s  %.0f steps/s  ETA %.1f s%s",
                 tty_ ? "\r" : "", stage_.c_str(), static_cast<long long>(done),
                 static_cast<long long>(total_), t_s, el > 0 ? double(steps) / el : 0.0, eta,
                 tty_ ? "   " : "\n");
  else
    std::fprintf(stderr, "%s%s: %s %lld/%lld  %.2f %ss/s  ETA %.1f s%s", tty_ ? "\r" : "", stage_.c_str(),
                 unit_.c_str(), static_cast<long long>(done), static_cast<long long>(total_),
                 el > 0 ? double(here) / el : 0.0, unit_.c_str(), eta, tty_ ? "   " : "\n");
  std::fflush(stderr);
  printed_ = true;
}

void Progress::end_line() {
  if (printed_ && tty_ && !quiet_) std::fputc('\n', stderr);
  printed_ = false;
}

void Progress::finish(std::int64_t done, double t_s, std::int64_t steps) {
  if (quiet_) return;
  const double el = elapsed_s();
  end_line();
  const double here = double(done - base_done_), steps_here = double(steps - base_steps_);
  std::fprintf(stderr, "%s: %lld frames, %.3f s simulated, %lld steps in %.2f s (%.1f frames/s, %.0f steps/s)%s\n",
               stage_.c_str(), static_cast<long long>(done), t_s, static_cast<long long>(steps), el,
               el > 0 ? here / el : 0.0, el > 0 ? steps_here / el : 0.0,
               base_done_ > 0 ? (" (resumed after frame " + std::to_string(base_done_) + ")").c_str() : "");
}

}  // namespace drape
