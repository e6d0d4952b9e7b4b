// Where a batch of independent tasks runs: a pool of processes on this machine, or a
// Slurm cluster through its command-line tools (sbatch, squeue, scancel; libslurm is not
// linked: its ABI changes with every release, the tools' flags do not). docs/cluster.md.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace drape {

/// Independent tasks, by name, and what runs each and what runs after them all.
struct TaskBatch {
  std::string name;                ///< the Slurm job name ("drape-catalogue")
  std::vector<std::string> ids;    ///< the tasks (a catalogue's job ids)
  /// local pool: runs task i in a forked worker; throws on failure (its message is the
  /// task's error)
  std::function<void(std::size_t)> run_task;
  /// local pool: called in the parent as each task ends (i, its worker's exit status was 0)
  std::function<void(std::size_t, bool)> task_ended;
  /// Slurm: the command line that runs one task on a node, the task's id appended
  std::vector<std::string> task_argv;
  /// Slurm: the command line run once every task ended, failed or not (the index)
  std::vector<std::string> after_argv;
  std::filesystem::path state_dir; ///< Slurm: the task lists, the script, the logs, submission.json
};

/// Runs the tasks in up to `workers` forked processes at once (each dies with its parent;
/// with more than one, each runs OpenMP and llvmpipe on one thread); returns how many failed.
int run_local_pool(const TaskBatch& batch, int workers);

/// How tasks are submitted to Slurm.
struct SlurmOptions {
  std::string partition;              ///< --partition; empty: the cluster's default
  int max_parallel = 0;               ///< an array's %N throttle (tasks running at once); 0: none
  int time_limit_min = 0;             ///< --time per task, minutes; 0: the partition's
  int cpus_per_task = 1;              ///< --cpus-per-task (each task's threads)
  std::vector<std::string> sbatch_args;  ///< more sbatch options, each one argument
  int max_array_size = 1000;          ///< tasks per array (clusters cap it with MaxArraySize)
};

/// What was submitted: the arrays (each a job id and its tasks, index i of the array
/// running tasks[i]) and the job after them. Kept as state_dir/submission.json.
struct SlurmSubmission {
  struct Array {
    std::string job_id;
    std::vector<std::string> tasks;
  };
  std::vector<Array> arrays;
  std::string after_job_id;           ///< empty: none
  /// a task's Slurm log (its stdout and stderr), state_dir/logs/<array job>_<index>.out;
  /// empty when the task is in no array
  std::filesystem::path log_of(const std::filesystem::path& state_dir, const std::string& task) const;
};

/// Submits the tasks as job arrays (at most max_array_size tasks each) and the after
/// command as one job depending on every array (afterany); writes state_dir/tasks_<k>.txt,
/// task.sh and, last, submission.json. Throws std::runtime_error with sbatch's own message
/// when it refuses (or is not installed).
SlurmSubmission slurm_submit(const TaskBatch& batch, const SlurmOptions& options);

/// The submission recorded in state_dir; none when there is none (or it is unreadable).
std::optional<SlurmSubmission> read_submission(const std::filesystem::path& state_dir);

/// The submission's tasks still in the queue, "pending" or "running" by task (squeue),
/// and whether the after job is still queued. Throws std::runtime_error when squeue fails.
struct SlurmQueue {
  std::map<std::string, std::string> tasks;
  bool after_queued = false;
};
SlurmQueue slurm_queue(const SlurmSubmission& s);

/// Cancels the submission's pending tasks (scancel --state=PENDING); running ones finish.
void slurm_cancel_pending(const SlurmSubmission& s);
/// Cancels one job (scancel ID).
void slurm_cancel_job(const std::string& job_id);

/// One command's exit status and output (stdout and stderr, each cut at 1 MiB).
struct CommandOutput {
  int status = -1;                    ///< the exit status; -1: it could not be started
  std::string out, err;
};
/// Runs argv[0] (looked up on PATH) with its arguments, no shell.
CommandOutput run_command(const std::vector<std::string>& argv);

/// A word quoted for a POSIX shell ('...', with ' written '\'').
std::string shell_quote(const std::string& word);

/// Threads for this process from SLURM_CPUS_PER_TASK when it is set (a cluster task):
/// OpenMP's and llvmpipe's (LP_NUM_THREADS); returns the count (0: not set, nothing done).
int threads_from_slurm();

}  // namespace drape
