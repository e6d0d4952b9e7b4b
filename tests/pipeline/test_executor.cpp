// The executors' pieces that need no cluster: commands run without a shell, words quoted
// for one, the submission record and its logs, threads from SLURM_CPUS_PER_TASK, the local
// pool's failures; and the catalogue's Slurm flags refused without --executor slurm.
// (The Slurm backend itself runs on a real cluster: tests/slurm/catalogue_on_slurm.sh.)
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdlib>
#include <fstream>

#include "pipeline/jobs/executor.h"
#include "tests/support/test_support.h"

namespace drape {
namespace {

namespace fs = std::filesystem;

TEST(Executor, ACommandRunsWithoutAShellAndGivesItsStatusAndOutput) {
  CommandOutput r = run_command({"sh", "-c", "echo out; echo err >&2; exit 3"});
  EXPECT_EQ(r.status, 3);
  EXPECT_EQ(r.out, "out\n");
  EXPECT_EQ(r.err, "err\n");
  // an argument is one word, whatever it holds
  r = run_command({"printf", "%s|", "a b", "$HOME", "'q'"});
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out, "a b|$HOME|'q'|");
  r = run_command({"drape-no-such-program"});
  EXPECT_EQ(r.status, 127);
  EXPECT_NE(r.err.find("drape-no-such-program"), std::string::npos);
}

TEST(Executor, AQuotedWordReadsBackAsItselfInAShell) {
  for (const std::string w : {"plain", "two words", "it's", "$HOME `x` \"y\" \\ *", ""}) {
    const CommandOutput r = run_command({"sh", "-c", "printf %s " + shell_quote(w)});
    EXPECT_EQ(r.out, w) << w;
  }
}

TEST(Executor, TheSubmissionRecordNamesEachTasksLog) {
  test::TempDir dir;
  EXPECT_FALSE(read_submission(dir.path()));
  std::ofstream(dir.path() / "submission.json")
      << R"({"after_job_id": "12", "arrays": [{"job_id": "10", "tasks": ["a", "b"]}, {"job_id": "11", "tasks": ["c"]}]})";
  const std::optional<SlurmSubmission> s = read_submission(dir.path());
  ASSERT_TRUE(s);
  EXPECT_EQ(s->after_job_id, "12");
  EXPECT_EQ(s->log_of(dir.path(), "b"), dir.path() / "logs" / "10_1.out");
  EXPECT_EQ(s->log_of(dir.path(), "c"), dir.path() / "logs" / "11_0.out");
  EXPECT_TRUE(s->log_of(dir.path(), "z").empty());
  std::ofstream(dir.path() / "submission.json") << "{ not json";
  EXPECT_FALSE(read_submission(dir.path()));
}

TEST(Executor, ATaskTakesItsThreadsFromSlurm) {
  const int before = omp_get_max_threads();
  ::unsetenv("SLURM_CPUS_PER_TASK");
  EXPECT_EQ(threads_from_slurm(), 0);
  for (const char* bad : {"", "x", "0", "-2", "3x"}) {
    ::setenv("SLURM_CPUS_PER_TASK", bad, 1);
    EXPECT_EQ(threads_from_slurm(), 0) << bad;
  }
  ::setenv("SLURM_CPUS_PER_TASK", "3", 1);
  EXPECT_EQ(threads_from_slurm(), 3);
  EXPECT_EQ(omp_get_max_threads(), 3);
  EXPECT_STREQ(std::getenv("LP_NUM_THREADS"), "3");
  ::unsetenv("SLURM_CPUS_PER_TASK");
  ::unsetenv("LP_NUM_THREADS");
  omp_set_num_threads(before);
}

TEST(Executor, TheLocalPoolRunsEveryTaskAndCountsTheFailures) {
  test::TempDir dir;
  TaskBatch b;
  b.name = "test";
  for (int i = 0; i < 5; ++i) b.ids.push_back("t" + std::to_string(i));
  // each task leaves a file; task 3 throws, task 4 dies of a signal
  b.run_task = [&](std::size_t i) {
    std::ofstream(dir.path() / b.ids[i]) << i;
    if (i == 3) throw std::runtime_error("no");
    if (i == 4) std::abort();
  };
  std::vector<int> ended(5, -1);
  b.task_ended = [&](std::size_t i, bool ok) { ended[i] = ok ? 1 : 0; };
  EXPECT_EQ(run_local_pool(b, 2), 2);
  for (int i = 0; i < 5; ++i) {
    EXPECT_TRUE(fs::exists(dir.path() / b.ids[size_t(i)])) << i;
    EXPECT_EQ(ended[size_t(i)], i < 3 ? 1 : 0) << i;
  }
}

TEST(Executor, SlurmFlagsNeedTheSlurmExecutor) {
  test::TempDir dir;
  for (const char* flag : {"--wait", "--partition p", "--max-parallel 2", "--time-limit 5", "--sbatch-arg=--hold"}) {
    const test::CommandResult r = test::run_drape(std::string("catalogue none.toml ") + flag, dir.path());
    EXPECT_EQ(r.exit_code, 2) << flag << ": " << r.output;
    EXPECT_NE(r.output.find("need --executor slurm"), std::string::npos) << r.output;
  }
  const test::CommandResult r = test::run_drape("catalogue none.toml --executor pbs", dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

}  // namespace
}  // namespace drape
