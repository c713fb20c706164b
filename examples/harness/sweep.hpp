// Sweeps: seeds x methods x settings of one program in one command. A sweep file names them; the
// plan makes one job per stage key (RNet, graph: built once, shared through a cache), one per
// trained policy, one per evaluation and a final compare; a launcher runs the plan, locally with
// N worker processes or on SLURM as job arrays. Every job runs in the sweep directory with paths
// relative to it, so the results are the same through either launcher.
#pragma once

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gofresh/core/config.hpp>
#include <gofresh/core/file.hpp>

#include "environment.hpp"
#include "files.hpp"
#include "methods.hpp"
#include "pipeline.hpp"
#include "presets.hpp"
#include "run_config.hpp"
#include "run_request.hpp"
#include "stage_cache.hpp"

#if defined(__unix__) || defined(__APPLE__)
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>
#endif

namespace gofresh::examples {

/// What a sweep runs (the sweep file, JSON):
///
///   {"preset": "small", "seeds": [0, 1, 2], "methods": ["gofresh", "her"],
///    "set": ["policy.trainer.epochs=60"],                      // every run
///    "grid": {"policy.gofresh.rnet_weight": [1, 10]},          // crossed
///    "evaluations": [{"planner": "graph"}, {"planner": "none", "goals": "goals.csv"}],
///    "slurm": {"cpus_per_task": 1, "mem": "4G", "time": "04:00:00", "partition": ""}}
struct SweepSpec {
  std::string preset;
  std::vector<std::uint64_t> seeds{0};
  std::vector<std::string> methods{"gofresh"};
  std::vector<std::string> set;
  std::vector<std::pair<std::string, std::vector<std::string>>> grid;
  struct Evaluation {
    std::string planner = "both";
    std::string goals;
  };
  std::vector<Evaluation> evaluations;
  struct Slurm {
    int cpus_per_task = 1;
    std::string mem = "4G";
    std::string time = "04:00:00";
    std::string partition;
  } slurm;
  int threads = 1;  ///< per job
};

/// Reads a sweep file.
/// @throws IoError naming the file; std::invalid_argument naming the field at fault.
inline SweepSpec read_sweep(const std::filesystem::path& file) {
  const nlohmann::json j = read_json(file);
  const std::string where = file.string();
  auto fail = [&](const std::string& what) -> void {
    throw std::invalid_argument(cat(where, ": ", what));
  };
  if (!j.is_object()) fail("a sweep file is a JSON object");
  SweepSpec s;
  auto text = [&](const nlohmann::json& v, const std::string& field) {
    if (!v.is_string() && !v.is_number() && !v.is_boolean())
      fail(cat("'", field, "' must hold strings or numbers, got ", v.dump()));
    return v.is_string() ? v.get<std::string>() : v.dump();
  };
  for (const auto& [key, v] : j.items()) {
    if (key == "preset") {
      if (!v.is_string()) fail("'preset' must be a string");
      s.preset = v.get<std::string>();
    } else if (key == "seeds") {
      if (!v.is_array() || v.empty()) fail("'seeds' must be a non-empty list of integers >= 0");
      s.seeds.clear();
      for (const auto& x : v) {
        if (!x.is_number_unsigned()) fail(cat("'seeds': ", x.dump(), " is not an integer >= 0"));
        s.seeds.push_back(x.get<std::uint64_t>());
      }
    } else if (key == "methods") {
      if (!v.is_array() || v.empty()) fail("'methods' must be a non-empty list of method names");
      s.methods.clear();
      for (const auto& x : v) {
        const std::string m = text(x, "methods");
        try {
          (void)parse_method(m);
        } catch (const std::invalid_argument& e) {
          fail(cat("'methods': ", e.what()));
        }
        s.methods.push_back(m);
      }
    } else if (key == "set") {
      if (!v.is_array()) fail("'set' must be a list of \"NAME=VALUE\"");
      for (const auto& x : v) s.set.push_back(text(x, "set"));
    } else if (key == "grid") {
      if (!v.is_object()) fail("'grid' must map setting names to lists of values");
      for (const auto& [name, values] : v.items()) {
        if (!values.is_array() || values.empty())
          fail(cat("'grid.", name, "' must be a non-empty list of values"));
        std::vector<std::string> vs;
        for (const auto& x : values) vs.push_back(text(x, "grid." + name));
        s.grid.emplace_back(name, vs);
      }
    } else if (key == "evaluations") {
      if (!v.is_array()) fail("'evaluations' must be a list of {\"planner\", \"goals\"}");
      for (const auto& e : v) {
        SweepSpec::Evaluation ev;
        if (!e.is_object()) fail("'evaluations' must be a list of objects");
        for (const auto& [k, x] : e.items()) {
          if (k == "planner")
            ev.planner = text(x, "evaluations.planner");
          else if (k == "goals")
            ev.goals = text(x, "evaluations.goals");
          else
            fail(cat("'evaluations.", k, "' is not one of planner, goals"));
        }
        if (ev.planner != "none" && ev.planner != "graph" && ev.planner != "both")
          fail(cat("'evaluations.planner': '", ev.planner, "' is not one of none, graph, both"));
        s.evaluations.push_back(ev);
      }
    } else if (key == "slurm") {
      if (!v.is_object()) fail("'slurm' must be an object");
      for (const auto& [k, x] : v.items()) {
        if (k == "cpus_per_task" && x.is_number_unsigned() && x.get<int>() >= 1)
          s.slurm.cpus_per_task = x.get<int>();
        else if (k == "mem" && x.is_string())
          s.slurm.mem = x.get<std::string>();
        else if (k == "time" && x.is_string())
          s.slurm.time = x.get<std::string>();
        else if (k == "partition" && x.is_string())
          s.slurm.partition = x.get<std::string>();
        else
          fail(cat("'slurm.", k, "': not one of cpus_per_task (>= 1), mem, time, partition"));
      }
    } else if (key == "threads") {
      if (!v.is_number_unsigned() || v.get<int>() < 1) fail("'threads' must be an integer >= 1");
      s.threads = v.get<int>();
    } else {
      fail(cat("'", key,
               "' is not one of preset, seeds, methods, set, grid, evaluations, slurm, "
               "threads"));
    }
  }
  return s;
}

/// One job of a sweep: the program's arguments, run in the sweep directory.
struct SweepJob {
  std::string id;    ///< also the name of its log (logs/<id>.log) and state files
  std::string kind;  ///< rnet, graph, policy, eval or compare
  std::vector<std::string> args;
  std::vector<std::string> deps;     ///< ids of the jobs it runs after
  std::vector<std::string> results;  ///< the result files it writes (for compare)
};

/// The jobs of a sweep in an order that runs each after its dependencies.
struct SweepPlan {
  std::vector<SweepJob> jobs;
};

inline const std::vector<std::string>& sweep_kinds() {
  static const std::vector<std::string> kinds = {"rnet", "graph", "policy", "eval", "compare"};
  return kinds;
}

namespace detail {

// A name for file paths from setting values: letters, digits, '.', '-', '_', '='.
inline std::string path_safe(std::string s) {
  for (char& ch : s)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.' && ch != '-' && ch != '_' &&
        ch != '=')
      ch = '_';
  return s;
}

}  // namespace detail

/// Plans `s` for the program of `spec`: one RNet job per RNet key and one graph job per graph
/// key (for the runs that use the memory: the methods on the RNet, and any run evaluated with
/// the planner), one policy job per distinct trained policy (a grid value that does not change a
/// method's policy trains it once), one job per distinct evaluation (a grid over eval settings
/// evaluates the one policy with each) and a final compare.
/// @throws std::invalid_argument naming a setting or preset of the sweep at fault.
template <GoalEnvironment E>
SweepPlan plan_sweep(const EnvironmentSpec<E>& spec, const Presets& presets, const SweepSpec& s) {
  SweepPlan plan;
  std::set<std::string> have;
  // policy key id -> its job and folder
  std::map<std::string, std::pair<std::string, std::string>> policy_of;
  std::set<std::string> evaluated;
  std::vector<std::string> results;
  // The grid's combinations, the first setting slowest.
  std::vector<std::vector<std::string>> combos = {{}};
  for (const auto& [name, values] : s.grid) {
    std::vector<std::vector<std::string>> next;
    for (const auto& c : combos)
      for (const auto& v : values) {
        auto d = c;
        d.push_back(name + "=" + v);
        next.push_back(d);
      }
    combos = next;
  }
  auto add = [&](SweepJob job) {
    if (have.insert(job.id).second) plan.jobs.push_back(std::move(job));
  };
  std::vector<SweepJob> later;  // policy, eval: after every stage job
  for (const auto& combo : combos) {
    std::string variant;
    for (const auto& c : combo) {
      const std::string name = c.substr(0, c.find('=')), value = c.substr(c.find('=') + 1);
      variant += cat(variant.empty() ? "" : ",", name.substr(name.rfind('.') + 1), "=", value);
    }
    variant = variant.empty() ? "base" : detail::path_safe(variant);
    for (const std::uint64_t seed : s.seeds)
      for (const std::string& method : s.methods) {
        std::vector<std::string> sets = s.set;
        sets.insert(sets.end(), combo.begin(), combo.end());
        sets.push_back("policy.method=" + method);
        sets.push_back(cat("seed=", seed));
        const RunConfig c = resolve_config(spec.defaults, presets, {s.preset, "", sets});
        const StageKeys keys = stage_keys(c, spec.program, std::nullopt, std::nullopt, 0);
        std::vector<std::string> args;
        if (!s.preset.empty()) args.insert(args.end(), {"--preset", s.preset});
        for (const auto& x : sets) args.insert(args.end(), {"--set", x});
        args.insert(args.end(), {"--threads", cat(s.threads), "--cache", "cache"});
        auto with = [&](std::vector<std::string> extra) {
          std::vector<std::string> a = args;
          a.insert(a.end(), extra.begin(), extra.end());
          return a;
        };
        std::vector<std::string> policy_deps;
        if (uses_rnet(parse_method(method)) || c.eval.mode != "none" ||
            std::any_of(s.evaluations.begin(), s.evaluations.end(),
                        [](const auto& e) { return e.planner != "none"; })) {
          const std::string rnet = "rnet-" + key_id(keys.rnet);
          const std::string graph = "graph-" + key_id(keys.graph);
          add({rnet, "rnet", with({"--stop-after", "rnet", "--out", "stages/" + rnet}), {}, {}});
          add({graph,
               "graph",
               with({"--stop-after", "graph", "--out", "stages/" + graph}),
               {rnet},
               {}});
          policy_deps = {graph};
        }
        // A policy is trained once: a combination that changes only its evaluation (a grid over
        // eval.*) evaluates the policy of the first combination that trained it, in its folder.
        const std::string policy_key = key_id(keys.policy);
        const auto [trained, fresh] =
            policy_of.try_emplace(policy_key, cat("policy-", variant, "-s", seed, "-", method),
                                  cat("runs/", variant, "-s", seed));
        const std::string& policy = trained->second.first;
        const std::string& out = trained->second.second;
        // The evaluations planned so far, by their key (which holds the policy's) and goal
        // file; without the planner its settings do not count.
        auto eval_key = [&](RunConfig ec) {
          if (ec.eval.mode == "none") ec.eval.planner = {};
          return cat(key_id(stage_keys(ec, spec.program, std::nullopt, std::nullopt, 0).eval), "/",
                     ec.eval.goals);
        };
        if (fresh) {
          const std::string result = out + "/" + method + "/results.json";
          later.push_back({policy, "policy", with({"--out", out}), policy_deps, {result}});
          results.push_back(result);
          evaluated.insert(eval_key(c));
        }
        auto evaluate = [&](const RunConfig& ec, std::vector<std::string> extra) {
          if (!evaluated.insert(eval_key(ec)).second) return;
          const std::string file = out + "/" + method + "/" + eval_only_file_name(ec);
          extra.insert(extra.begin(), {"--out", out, "--eval-only"});
          later.push_back({cat("eval-", variant, "-s", seed, "-", method, "-",
                               detail::path_safe(std::filesystem::path(file).stem().string())),
                           "eval",
                           with(extra),
                           {policy},
                           {file}});
          results.push_back(file);
        };
        evaluate(c, {});  // a combination whose policy another trained: its own evaluation
        for (const auto& e : s.evaluations) {
          RunConfig ec = c;
          ec.eval.mode = e.planner;
          ec.eval.goals = e.goals;  // the file's name, for the result file's
          std::vector<std::string> extra = {"--planner", e.planner};
          // Jobs run in the sweep directory: a goal file by its absolute path.
          if (!e.goals.empty())
            extra.insert(
                extra.end(),
                {"--eval-goals", std::filesystem::absolute(e.goals).lexically_normal().string()});
          evaluate(ec, extra);
        }
      }
  }
  std::vector<std::string> all;
  for (auto& job : later) {
    all.push_back(job.id);
    add(std::move(job));
  }
  std::vector<std::string> args = {"compare"};
  args.insert(args.end(), results.begin(), results.end());
  args.insert(args.end(),
              {"--table", "table.md", "--json", "table.json", "--picture", "compare.svg"});
  add({"compare", "compare", args, all, {}});
  return plan;
}

/// The plan as JSON (DIR/plan.json).
inline nlohmann::json plan_json(const SweepPlan& plan) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& job : plan.jobs)
    j.push_back({{"id", job.id},
                 {"kind", job.kind},
                 {"args", job.args},
                 {"deps", job.deps},
                 {"results", job.results}});
  return {{"jobs", j}};
}

/// Reads DIR/plan.json.
/// @throws IoError naming the file when it is not a plan.
inline SweepPlan read_plan(const std::filesystem::path& file) {
  const nlohmann::json j = read_json(file);
  SweepPlan plan;
  try {
    for (const auto& job : j.at("jobs"))
      plan.jobs.push_back({job.at("id").get<std::string>(), job.at("kind").get<std::string>(),
                           job.at("args").get<std::vector<std::string>>(),
                           job.at("deps").get<std::vector<std::string>>(),
                           job.at("results").get<std::vector<std::string>>()});
  } catch (const nlohmann::json::exception& e) {
    throw IoError(cat(file.string(), ": not a sweep plan (", e.what(), ")"));
  }
  return plan;
}

/// Forgets that a job of `before` (the sweep directory's earlier plan) is done when the job of
/// the same id in `after` runs otherwise (other arguments: a sweep file edited, or the compare
/// of a sweep grown by methods or seeds), so that it runs again; jobs whose arguments are the
/// same keep their state.
inline void forget_changed_jobs(const SweepPlan& before, const SweepPlan& after,
                                const std::filesystem::path& dir) {
  std::map<std::string, const SweepJob*> old;
  for (const auto& job : before.jobs) old[job.id] = &job;
  for (const auto& job : after.jobs) {
    const auto it = old.find(job.id);
    if (it != old.end() && it->second->args != job.args)
      std::filesystem::remove(dir / "state" / (job.id + ".done"));
  }
}

/// A job's state in the sweep directory: done (state/<id>.done), failed (state/<id>.failed,
/// with its exit code), running (state/<id>.running), or none of them.
inline std::string job_state(const std::filesystem::path& dir, const std::string& id) {
  for (const char* s : {"done", "failed", "running"})
    if (std::filesystem::exists(dir / "state" / cat(id, ".", s))) return s;
  return "";
}

/// The last line of a job's log (for failures).
inline std::string last_log_line(const std::filesystem::path& dir, const std::string& id) {
  const auto log = dir / "logs" / (id + ".log");
  if (!std::filesystem::exists(log)) return "(no log)";
  std::string text = read_file(log);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  const auto nl = text.rfind('\n');
  return nl == std::string::npos ? text : text.substr(nl + 1);
}

/// Runs `plan` in `dir` with `workers` processes of `exe` (each job's args after it), in
/// dependency order: a job that is done (an earlier invocation) is skipped, a failed one is
/// tried again, and the dependents of a job that fails now are not started. Each job's output
/// goes to DIR/logs/<id>.log. Killed, it resumes where it stopped when run again (a policy
/// from its checkpoint). Returns the number of jobs not done.
/// `held` is the caller's lock on `dir` (one that planned the sweep there under it); without
/// one, run_local takes it.
/// @throws IoError when another launcher runs in `dir`.
inline int run_local(const SweepPlan& plan, const std::filesystem::path& dir, int workers,
                     const std::string& exe, const std::string& program,
                     const DirectoryLock* held = nullptr) {
  namespace fs = std::filesystem;
  make_directories(dir / "state");
  make_directories(dir / "logs");
  std::optional<DirectoryLock> lock;
  if (held == nullptr) lock.emplace(dir);
  std::map<std::string, std::string> state;  // done, failed, blocked, running
#if defined(__unix__) || defined(__APPLE__)
  for (const auto& job : plan.jobs) {
    const std::string s = job_state(dir, job.id);
    if (s == "done") state[job.id] = "done";
    fs::remove(dir / "state" / (job.id + ".failed"));
    // A job of a launcher that was killed: gone, or still running on its own.
    const fs::path running_file = dir / "state" / (job.id + ".running");
    if (s == "running") {
      const std::string pid = read_file(running_file);
      const long p = std::strtol(pid.c_str(), nullptr, 10);
      if (p > 0 && ::kill(static_cast<pid_t>(p), 0) == 0)
        throw IoError(cat(running_file.string(), ": job ", job.id, " is still running (pid ", p,
                          ") from an earlier launcher; wait for it or stop it, then run the sweep "
                          "again"));
      fs::remove(running_file);
    }
  }
  std::map<pid_t, std::string> running;
  auto write_state = [&](const std::string& id, const std::string& s, const std::string& text) {
    write_file_atomic(dir / "state" / (id + "." + s), text + "\n");
  };
  auto start = [&](const SweepJob& job) {
    const std::string log = (dir / "logs" / (job.id + ".log")).string();
    std::vector<std::string> argv = {exe};
    argv.insert(argv.end(), job.args.begin(), job.args.end());
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0) throw IoError(cat(dir.string(), ": cannot start a job (fork failed)"));
    if (pid == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
      if (fd < 0 || ::chdir(dir.c_str()) != 0) ::_exit(127);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::execv(exe.c_str(), cargv.data());
      ::_exit(127);
    }
    running[pid] = job.id;
    state[job.id] = "running";
    write_state(job.id, "running", cat(pid));
    std::fprintf(stderr, "%s sweep: started %s\n", program.c_str(), job.id.c_str());
  };
  while (true) {
    // Start what is ready, in plan order; block the dependents of failures.
    bool changed = true;
    while (changed) {
      changed = false;
      for (const auto& job : plan.jobs) {
        if (state.contains(job.id)) continue;
        bool ready = true, blocked = false;
        for (const auto& d : job.deps) {
          const auto it = state.find(d);
          const std::string s = it == state.end() ? "" : it->second;
          ready = ready && s == "done";
          blocked = blocked || s == "failed" || s == "blocked";
        }
        if (blocked) {
          state[job.id] = "blocked";
          changed = true;
        } else if (ready && static_cast<int>(running.size()) < workers) {
          start(job);
          changed = true;
        }
      }
    }
    if (running.empty()) break;
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw IoError(cat(dir.string(), ": waiting for the jobs failed"));
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const std::string id = it->second;
    running.erase(it);
    fs::remove(dir / "state" / (id + ".running"));
    const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (rc == 0) {
      state[id] = "done";
      write_state(id, "done", "0");
      std::fprintf(stderr, "%s sweep: done %s\n", program.c_str(), id.c_str());
    } else {
      state[id] = "failed";
      write_state(id, "failed", cat(rc));
      std::fprintf(stderr, "%s sweep: FAILED %s (exit %d): %s\n", program.c_str(), id.c_str(), rc,
                   last_log_line(dir, id).c_str());
    }
  }
#else
  (void)exe;
  (void)workers;
  throw IoError("the local launcher needs a POSIX system");
#endif
  int not_done = 0;
  for (const auto& job : plan.jobs) not_done += state[job.id] == "done" ? 0 : 1;
  return not_done;
}

/// A word for a POSIX shell: in single quotes.
inline std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char ch : s) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return out + "'";
}

/// Writes the SLURM scripts of `plan` into DIR/slurm: per kind of job an array script
/// (<kind>.sh) and its jobs (<kind>.jobs, one per line: id, then the arguments). A task runs its
/// job in DIR, its output in DIR/logs/<id>.log; SIGUSR1 (sent 120 s before the time limit) makes
/// a policy write its checkpoint and stop, and the task requeues itself. Returns the scripts in
/// submission order; each array runs after the one before it (afterok).
inline std::vector<std::filesystem::path> write_slurm_scripts(const SweepPlan& plan,
                                                              const std::filesystem::path& dir,
                                                              const std::string& exe,
                                                              const SweepSpec::Slurm& slurm,
                                                              const std::string& program) {
  namespace fs = std::filesystem;
  make_directories(dir / "slurm");
  make_directories(dir / "logs");
  make_directories(dir / "state");
  std::vector<fs::path> scripts;
  const std::string abs = fs::absolute(dir).lexically_normal().string();
  for (const auto& kind : sweep_kinds()) {
    std::string lines;
    int n = 0;
    for (const auto& job : plan.jobs) {
      if (job.kind != kind) continue;
      lines += job.id;
      for (const auto& a : job.args) {
        lines += ' ';
        lines += shell_quote(a);
      }
      lines += "\n";
      ++n;
    }
    if (n == 0) continue;
    write_file_atomic(dir / "slurm" / (kind + ".jobs"), lines);
    std::string sh = cat(
        "#!/bin/sh\n", "#SBATCH --job-name=gofresh-", program, "-", kind, "\n",
        "#SBATCH --array=0-", n - 1, "\n", "#SBATCH --output=", abs, "/logs/slurm-", kind,
        "-%a.out\n", "#SBATCH --cpus-per-task=", slurm.cpus_per_task, "\n",
        "#SBATCH --mem=", slurm.mem, "\n", "#SBATCH --time=", slurm.time, "\n",
        "#SBATCH --requeue\n", "#SBATCH --signal=B:USR1@120\n",
        slurm.partition.empty() ? std::string()
                                : cat("#SBATCH --partition=", slurm.partition, "\n"),
        "cd ", shell_quote(abs), " || exit 1\n",
        "line=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" slurm/", kind, ".jobs)\n",
        "id=${line%% *}\n", "[ -e \"state/$id.done\" ] && exit 0\n", "rm -f \"state/$id.failed\"\n",
        "eval \"set -- ${line#* }\"\n", "child=\n", "trap 'kill -USR1 $child 2>/dev/null' USR1\n",
        shell_quote(exe), " \"$@\" >> \"logs/$id.log\" 2>&1 &\n", "child=$!\n",
        "while :; do wait $child; rc=$?; kill -0 $child 2>/dev/null || break; done\n",
        "if [ $rc -eq 0 ]; then echo 0 > \"state/$id.done.tmp\" && mv \"state/$id.done.tmp\" "
        "\"state/$id.done\"; exit 0; fi\n",
        "if [ $rc -eq ", kPreemptedExitCode,
        " ]; then scontrol requeue \"${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}\"; exit 0; fi\n",
        "echo $rc > \"state/$id.failed\"\n", "exit $rc\n");
    const fs::path script = dir / "slurm" / (kind + ".sh");
    write_file_atomic(script, sh);
    fs::permissions(script, fs::perms::owner_exec, fs::perm_options::add);
    scripts.push_back(script);
  }
  return scripts;
}

/// Runs a command, returning its standard output and exit code.
inline std::pair<std::string, int> run_command(const std::string& command) {
  std::string out;
  FILE* p = ::popen(command.c_str(), "r");
  if (p == nullptr) return {"", -1};
  char buf[4096];
  while (const std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = ::pclose(p);
  return {out, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

/// Submits the scripts in order, each array after the one before (afterok), and records the
/// SLURM job ids in DIR/slurm/submitted.json (and submitted.txt, "kind id" per line).
/// @throws IoError naming the script sbatch refused.
inline std::vector<std::string> submit_slurm(const std::vector<std::filesystem::path>& scripts,
                                             const std::filesystem::path& dir) {
  std::vector<std::string> ids;
  for (const auto& script : scripts) {
    const std::string command =
        cat("sbatch --parsable",
            ids.empty() ? std::string() : cat(" --dependency=afterok:", ids.back()), " ",
            shell_quote(script.string()), " 2>&1");
    auto [out, rc] = run_command(command);
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
    if (rc != 0) throw IoError(cat(script.string(), ": sbatch refused it: ", out));
    ids.push_back(out.substr(0, out.find(';')));
  }
  std::vector<std::string> kinds;
  std::string text;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    kinds.push_back(scripts[i].stem().string());
    text += kinds.back() + " " + ids[i] + "\n";
  }
  write_json(dir / "slurm" / "submitted.json", {{"arrays", ids}, {"kinds", kinds}});
  write_file_atomic(dir / "slurm" / "submitted.txt", text);  // for scripts: "kind id" lines
  return ids;
}

/// Per kind of job: how many are done, running, queued and failed (and the failures' last log
/// lines); `squeue` tells the running and queued of a SLURM sweep. Returns the text and whether
/// every job is done.
inline std::pair<std::string, bool> sweep_status(const std::filesystem::path& dir) {
  const SweepPlan plan = read_plan(dir / "plan.json");
  std::set<std::string> slurm_running, slurm_queued;
  const auto submitted = dir / "slurm" / "submitted.json";
  if (std::filesystem::exists(submitted)) {
    std::string ids;
    for (const auto& id : read_json(submitted).value("arrays", std::vector<std::string>{}))
      ids += (ids.empty() ? "" : ",") + id;
    // One line per task: array index and state.
    const auto [out, rc] = run_command("squeue -h -r -j " + ids + " -o '%K %T %j' 2>/dev/null");
    if (rc == 0) {
      std::istringstream in(out);
      std::string index, st, name;
      while (in >> index >> st >> name) {
        const std::string kind = name.substr(name.rfind('-') + 1);
        (st == "RUNNING" ? slurm_running : slurm_queued).insert(kind + "#" + index);
      }
    }
  }
  std::map<std::string, std::map<std::string, int>> counts;
  std::map<std::string, int> index_of_kind;
  std::string failures;
  bool all_done = true;
  for (const auto& job : plan.jobs) {
    const int index = index_of_kind[job.kind]++;
    std::string s = job_state(dir, job.id);
    const std::string task = cat(job.kind, "#", index);
    if (s.empty() || s == "running")
      s = slurm_running.contains(task) ? "running" : slurm_queued.contains(task) ? "queued" : s;
    if (s.empty()) s = "waiting";
    ++counts[job.kind][s];
    all_done = all_done && s == "done";
    if (s == "failed") failures += cat("  ", job.id, ": ", last_log_line(dir, job.id), "\n");
  }
  std::string text;
  for (const auto& kind : sweep_kinds()) {
    if (!counts.contains(kind)) continue;
    text += cat(kind, ":");
    for (const char* s : {"done", "running", "queued", "waiting", "failed"})
      if (counts[kind][s] > 0) text += cat(" ", counts[kind][s], " ", s);
    text += "\n";
  }
  if (!failures.empty()) text += "failed:\n" + failures;
  return {text, all_done};
}

/// Waits for a SLURM sweep to end (no task of it left in squeue); cancels the tasks whose
/// dependencies failed (they would wait forever). Returns whether every job is done.
inline bool wait_slurm(const std::filesystem::path& dir, const std::vector<std::string>& ids) {
  std::string list;
  for (const auto& id : ids) list += (list.empty() ? "" : ",") + id;
  while (true) {
    const auto [out, rc] = run_command("squeue -h -j " + list + " -o '%i %r' 2>/dev/null");
    if (rc == 0 && out.find_first_not_of(" \n") == std::string::npos) break;
    if (out.find("DependencyNeverSatisfied") != std::string::npos)
      (void)run_command("scancel " + list);
    std::this_thread::sleep_for(std::chrono::seconds(3));
  }
  return sweep_status(dir).second;
}

}  // namespace gofresh::examples
