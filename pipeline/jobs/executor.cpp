#include "pipeline/jobs/executor.h"

#include <omp.h>
#include <poll.h>
#include <pwd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "pipeline/io/atomic_file.h"

namespace drape {

namespace fs = std::filesystem;

int run_local_pool(const TaskBatch& batch, int workers) {
  workers = std::max(1, std::min<int>(workers, static_cast<int>(batch.ids.size())));
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  int failed = 0;
  std::fflush(stdout);
  std::fflush(stderr);
  const long parent = static_cast<long>(::getpid());
  while (next < batch.ids.size() || !running.empty()) {
    while (next < batch.ids.size() && static_cast<int>(running.size()) < workers) {
      const std::size_t i = next++;
      const pid_t pid = ::fork();
      if (pid < 0) throw std::runtime_error(batch.name + ": cannot start a worker process");
      if (pid == 0) {
        die_with_parent(parent);
        if (workers > 1) {  // the workers fill the cores already
          ::setenv("LP_NUM_THREADS", "1", 0);
          omp_set_num_threads(1);
        }
        int status = 0;
        try {
          batch.run_task(i);
        } catch (...) {
          status = 1;
        }
        std::fflush(stderr);
        ::_exit(status);
      }
      running[pid] = i;
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) break;
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    failed += ok ? 0 : 1;
    if (batch.task_ended) batch.task_ended(it->second, ok);
    running.erase(it);
  }
  return failed;
}

CommandOutput run_command(const std::vector<std::string>& argv) {
  CommandOutput r;
  if (argv.empty()) return r;
  int out[2], err[2];
  if (::pipe(out) != 0) return r;
  if (::pipe(err) != 0) {
    ::close(out[0]);
    ::close(out[1]);
    return r;
  }
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    for (int fd : {out[0], out[1], err[0], err[1]}) ::close(fd);
    return r;
  }
  if (pid == 0) {
    ::dup2(out[1], 1);
    ::dup2(err[1], 2);
    for (int fd : {out[0], out[1], err[0], err[1]}) ::close(fd);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execvp(args[0], args.data());
    std::fprintf(stderr, "%s: %s\n", argv[0].c_str(), std::strerror(errno));
    ::_exit(127);
  }
  ::close(out[1]);
  ::close(err[1]);
  constexpr std::size_t kCap = 1 << 20;
  pollfd fds[2] = {{out[0], POLLIN, 0}, {err[0], POLLIN, 0}};
  std::string* into[2] = {&r.out, &r.err};
  int open = 2;
  char buf[4096];
  while (open > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = ::read(fds[k].fd, buf, sizeof buf);
      if (n <= 0) {
        ::close(fds[k].fd);
        fds[k].fd = -1;
        --open;
      } else if (into[k]->size() < kCap) {
        into[k]->append(buf, std::min<std::size_t>(static_cast<std::size_t>(n), kCap - into[k]->size()));
      }
    }
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return r;
}

std::string shell_quote(const std::string& word) {
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

namespace {

std::string first_line(const std::string& s) {
  std::string t = s.substr(0, s.find('\n'));
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
  return t;
}

// sbatch --parsable prints "<job id>[;<cluster>]"
std::string submit(std::vector<std::string> argv, const std::string& what) {
  const CommandOutput r = run_command(argv);
  const std::string id = first_line(r.out).substr(0, first_line(r.out).find(';'));
  if (r.status != 0 || id.empty() || !std::all_of(id.begin(), id.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
    std::string cmd;
    for (const std::string& a : argv) cmd += (cmd.empty() ? "" : " ") + a;
    throw std::runtime_error("sbatch refused " + what + " (exit status " + std::to_string(r.status) + "): " +
                             (r.err.empty() ? first_line(r.out) : first_line(r.err)) + "\n  the command: " + cmd);
  }
  return id;
}

void add_common(std::vector<std::string>& argv, const SlurmOptions& o) {
  argv.push_back("--chdir=" + fs::current_path().string());
  if (!o.partition.empty()) argv.push_back("--partition=" + o.partition);
  if (o.time_limit_min > 0) argv.push_back("--time=" + std::to_string(o.time_limit_min));
  argv.insert(argv.end(), o.sbatch_args.begin(), o.sbatch_args.end());
}

std::string user_name() {
  if (const passwd* p = ::getpwuid(::getuid())) return p->pw_name;
  return std::to_string(::getuid());
}

}  // namespace

fs::path SlurmSubmission::log_of(const fs::path& state_dir, const std::string& task) const {
  for (const Array& a : arrays)
    for (std::size_t i = 0; i < a.tasks.size(); ++i)
      if (a.tasks[i] == task) return state_dir / "logs" / (a.job_id + "_" + std::to_string(i) + ".out");
  return {};
}

SlurmSubmission slurm_submit(const TaskBatch& b, const SlurmOptions& o) {
  fs::create_directories(b.state_dir / "logs");
  const fs::path script = b.state_dir / "task.sh";
  std::string exec;
  for (const std::string& a : b.task_argv) exec += shell_quote(a) + " ";
  write_file_atomic(script,
                    "#!/bin/bash\n"
                    "# One task of a drape batch on Slurm (written by drape): the task's id is line\n"
                    "# SLURM_ARRAY_TASK_ID + 1 of the task list given as the argument.\n"
                    "set -euo pipefail\n"
                    "id=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" \"$1\")\n"
                    "[ -n \"$id\" ] || { echo \"drape task: no line $((SLURM_ARRAY_TASK_ID + 1)) in $1\" >&2; exit 2; }\n"
                    "echo \"drape task $SLURM_ARRAY_JOB_ID.$SLURM_ARRAY_TASK_ID on $(hostname): $id\" >&2\n"
                    "exec " + exec + "\"$id\"\n");
  fs::permissions(script, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec | fs::perms::others_read |
                              fs::perms::others_exec);
  SlurmSubmission s;
  const std::size_t per = static_cast<std::size_t>(std::max(1, o.max_array_size));
  try {
    for (std::size_t first = 0, k = 0; first < b.ids.size(); first += per, ++k) {
      SlurmSubmission::Array a;
      a.tasks.assign(b.ids.begin() + static_cast<std::ptrdiff_t>(first),
                     b.ids.begin() + static_cast<std::ptrdiff_t>(std::min(b.ids.size(), first + per)));
      const fs::path list = b.state_dir / ("tasks_" + std::to_string(k) + ".txt");
      std::string text;
      for (const std::string& id : a.tasks) text += id + "\n";
      write_file_atomic(list, text);
      std::vector<std::string> argv{"sbatch", "--parsable", "--job-name=" + b.name,
                                    "--array=0-" + std::to_string(a.tasks.size() - 1) +
                                        (o.max_parallel > 0 ? "%" + std::to_string(o.max_parallel) : ""),
                                    "--output=" + (b.state_dir / "logs" / "%A_%a.out").string(),
                                    "--cpus-per-task=" + std::to_string(std::max(1, o.cpus_per_task))};
      add_common(argv, o);
      argv.push_back(script.string());
      argv.push_back(list.string());
      a.job_id = submit(argv, "the task array " + std::to_string(k + 1));
      s.arrays.push_back(a);
    }
    if (!b.after_argv.empty() && !s.arrays.empty()) {
      std::string dep = "--dependency=afterany";
      for (const auto& a : s.arrays) dep += ":" + a.job_id;
      std::string wrap;
      for (const std::string& a : b.after_argv) wrap += (wrap.empty() ? "" : " ") + shell_quote(a);
      std::vector<std::string> argv{"sbatch", "--parsable", "--job-name=" + b.name + "-after", dep,
                                    "--output=" + (b.state_dir / "logs" / "after_%j.out").string()};
      add_common(argv, o);
      argv.push_back("--wrap=" + wrap);
      s.after_job_id = submit(argv, "the job after the tasks");
    }
  } catch (...) {
    // nothing half-submitted stays queued
    std::vector<std::string> cancel{"scancel"};
    for (const auto& a : s.arrays) cancel.push_back(a.job_id);
    if (cancel.size() > 1) run_command(cancel);
    throw;
  }
  nlohmann::json j = {{"after_job_id", s.after_job_id}, {"arrays", nlohmann::json::array()}};
  for (const auto& a : s.arrays) j["arrays"].push_back({{"job_id", a.job_id}, {"tasks", a.tasks}});
  write_file_atomic(b.state_dir / "submission.json", j.dump(1) + "\n");
  return s;
}

std::optional<SlurmSubmission> read_submission(const fs::path& state_dir) {
  const fs::path f = state_dir / "submission.json";
  if (!fs::exists(f)) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(read_file(f));
    SlurmSubmission s;
    s.after_job_id = j.at("after_job_id").get<std::string>();
    for (const auto& a : j.at("arrays")) s.arrays.push_back({a.at("job_id").get<std::string>(), a.at("tasks").get<std::vector<std::string>>()});
    return s;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

SlurmQueue slurm_queue(const SlurmSubmission& s) {
  // every queued job of this user, array tasks one a line: "<array job>|<task index>|<state>"
  const CommandOutput r = run_command({"squeue", "-h", "-r", "-u", user_name(), "-o", "%F|%K|%t|%i"});
  if (r.status != 0) throw std::runtime_error("squeue failed (exit status " + std::to_string(r.status) + "): " + first_line(r.err));
  SlurmQueue q;
  std::istringstream in(r.out);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string part;
    while (std::getline(ls, part, '|')) f.push_back(part);
    if (f.size() < 4) continue;
    const std::string state = f[2] == "PD" ? "pending" : "running";  // R, CG, CF, S, ...: started
    if (f[3] == s.after_job_id || f[0] == s.after_job_id) q.after_queued = true;
    for (const auto& a : s.arrays) {
      if (f[0] != a.job_id) continue;
      char* end = nullptr;
      const long i = std::strtol(f[1].c_str(), &end, 10);
      if (end != f[1].c_str() && *end == '\0' && i >= 0 && static_cast<std::size_t>(i) < a.tasks.size())
        q.tasks[a.tasks[static_cast<std::size_t>(i)]] = state;
    }
  }
  return q;
}

void slurm_cancel_pending(const SlurmSubmission& s) {
  std::vector<std::string> argv{"scancel", "--state=PENDING"};
  for (const auto& a : s.arrays) argv.push_back(a.job_id);
  if (argv.size() == 2) return;
  const CommandOutput r = run_command(argv);
  if (r.status != 0) throw std::runtime_error("scancel failed (exit status " + std::to_string(r.status) + "): " + first_line(r.err));
}

void slurm_cancel_job(const std::string& job_id) {
  const CommandOutput r = run_command({"scancel", job_id});
  if (r.status != 0) throw std::runtime_error("scancel " + job_id + " failed (exit status " + std::to_string(r.status) + "): " + first_line(r.err));
}

int threads_from_slurm() {
  const char* v = std::getenv("SLURM_CPUS_PER_TASK");
  if (v == nullptr) return 0;
  char* end = nullptr;
  const long n = std::strtol(v, &end, 10);
  if (end == v || *end != '\0' || n < 1 || n > 4096) return 0;
  omp_set_num_threads(static_cast<int>(n));
  ::setenv("LP_NUM_THREADS", std::to_string(n).c_str(), 1);
  return static_cast<int>(n);
}

}  // namespace drape
