// ThreadGovernor: each frame on the thread count that ran faster lately, probes of the
// other count backing off while they confirm the choice, the most threads set again after.
#include <gtest/gtest.h>
#include <omp.h>

#include <vector>

#include "pipeline/jobs/thread_governor.h"

namespace drape {
namespace {

// runs `frames` frames whose wall time per step is per_step_s(threads); the counts chosen
std::vector<int> run(ThreadGovernor& g, int frames, double one_thread_s, double most_threads_s) {
  std::vector<int> chosen;
  for (int f = 0; f < frames; ++f) {
    const int t = g.begin_frame();
    EXPECT_EQ(omp_get_max_threads(), t);
    chosen.push_back(t);
    g.end_frame(100 * (t == 1 ? one_thread_s : most_threads_s), 100);
  }
  return chosen;
}

int count(const std::vector<int>& v, int threads) {
  int n = 0;
  for (int t : v) n += t == threads;
  return n;
}

TEST(ThreadGovernor, KeepsTheFasterCountAndProbesTheOtherLessAndLess) {
  omp_set_num_threads(2);
  {
    ThreadGovernor g(2);
    // an idle machine: two threads 1.4x faster; frame 2 measures one thread once
    std::vector<int> idle = run(g, 100, 1.4e-3, 1e-3);
    EXPECT_EQ(idle[0], 2);
    EXPECT_EQ(idle[1], 1);
    // each probe that confirms the choice doubles the wait (8 -> 16 after the first, then
    // 32): probes at frames 2, 19 and 52 of 100
    EXPECT_EQ(count(idle, 1), 3);
    EXPECT_EQ(idle[18], 1);
    EXPECT_EQ(idle[51], 1);
    // a busy machine: two threads 2.4x slower; the next probe notices, the average moves
    // within two probes, then one thread stays with rare probes of two
    std::vector<int> busy = run(g, 200, 1e-3, 2.4e-3);
    EXPECT_GE(count(busy, 1), 200 - 8);
    EXPECT_EQ(busy.back(), 1);
    EXPECT_EQ(g.frames_on(1) + g.frames_on(2), 300);
    // one thread only 5 % faster than two does not win (kMargin): its probes alone
    ThreadGovernor close(2);
    EXPECT_EQ(count(run(close, 50, 0.95e-3, 1e-3), 1), 2);
  }
  EXPECT_EQ(omp_get_max_threads(), 2);  // set again when the governor goes
}

TEST(ThreadGovernor, OneThreadAllowedIsOneThreadAlways) {
  omp_set_num_threads(1);
  ThreadGovernor g(1);
  EXPECT_EQ(count(run(g, 20, 1e-3, 1e-4), 1), 20);
  EXPECT_EQ(g.frames_on(1), 0);  // not counted: nothing to choose
}

}  // namespace
}  // namespace drape
