// The command line of the pipeline programs: a preset, a config file and --set NAME=VALUE make
// the run config; the common settings have options of their own; `compare` tabulates results.
#pragma once

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli.hpp"
#include "compare.hpp"
#include "environment.hpp"
#include "methods.hpp"
#include "pipeline.hpp"
#include "presets.hpp"
#include "run_config.hpp"
#include "run_request.hpp"
#include "sweep.hpp"

namespace gofresh::examples {

/// The options of a pipeline program.
struct ProgramOptions {
  RunRequest request;
  RunOptions run;
  std::vector<std::string> sets;  ///< --set, after the aliases
  /// The aliases of common settings, as --set NAME=VALUE in this order.
  std::vector<std::pair<std::string, std::string>> aliases;
  bool print_config = false;
  CLI::App* compare = nullptr;
  std::vector<std::string> compare_files;
  std::string picture, table, table_json;
  // sweep FILE --out DIR [--launcher local|slurm] [--workers N] [--dry-run] [--wait];
  // sweep status DIR
  CLI::App* sweep = nullptr;
  CLI::App* sweep_status = nullptr;
  std::string sweep_file, sweep_out, launcher = "local", status_dir;
  int workers = 0;
  bool dry_run = false, wait = false;
};

/// The options of a program whose presets are `presets`.
inline void add_program_options(CLI::App& app, ProgramOptions& o, const Presets& presets,
                                const std::string& goals_help) {
  std::string names;
  for (const auto& n : presets.names()) names += cat(names.empty() ? "" : ", ", n);
  app.add_option(
      "--preset", o.request.preset,
      cat("a preset (", names, "; default ", presets.default_name(), ") or a presets file"));
  app.add_option("--config", o.request.config_file,
                 "a run config (JSON, any subset of the settings) or a results.json to run again; "
                 "over the preset");
  app.add_option("--set", o.sets,
                 "NAME=VALUE: one setting, such as policy.gofresh.rnet_weight=10 (repeatable; "
                 "--print-config lists them all)");
  app.add_flag("--print-config", o.print_config, "print the resolved run config and exit");
  // The common settings: each is --set of one name.
  struct Alias {
    const char* option;
    const char* setting;
    const char* help;
  };
  const Alias aliases[] = {
      {"--method", "policy.method", "policy learning method (policy.method)"},
      {"--seed", "seed", "random seed (seed)"},
      {"--data", "data.dir", "load this dataset instead of generating one (data.dir)"},
      {"--episodes", "data.episodes", "episodes to generate (data.episodes)"},
      {"--length", "data.length", "steps per generated episode (data.length)"},
      {"--rnet-epochs", "rnet.trainer.epochs", "RNet epochs (rnet.trainer.epochs)"},
      {"--epochs", "policy.trainer.epochs", "policy epochs (policy.trainer.epochs)"},
      {"--eval-goals", "eval.goals", goals_help.c_str()},
      {"--planner", "eval.mode",
       "evaluation: the goal itself (none), waypoints of the memory (graph), or both, the final "
       "evaluation also with waypoints (eval.mode; default both)"}};
  for (const Alias& a : aliases) {
    auto* opt = app.add_option_function<std::string>(
        a.option, [&o, a](const std::string& v) { o.aliases.emplace_back(a.setting, v); }, a.help);
    if (std::string(a.option) == "--method") opt->check(CLI::IsMember(method_names()));
    if (std::string(a.option) == "--seed") opt->check(check_seed, "seed");
    if (std::string(a.option) == "--planner") opt->check(CLI::IsMember({"none", "graph", "both"}));
  }
  app.add_option("--threads", o.run.threads, "worker threads (results do not depend on it)")
      ->check(CLI::PositiveNumber);
  app.add_option("--out", o.run.out, "output directory");
  app.add_option("--cache", o.run.cache,
                 "a directory of RNet and graph files shared by runs of any settings (named by "
                 "their key); default: the output directory");
  app.add_option("--stop-after", o.run.stop_after, "last stage to run")
      ->check(CLI::IsMember({"rnet", "graph", "policy"}));
  app.add_flag("--eval-only", o.run.eval_only,
               "evaluate the method's trained policy (its checkpoint) without training, on "
               "the run's goals or those of --eval-goals; writes "
               "OUT/<method>/eval-<planner>[-<goal file's stem>].json");
  app.add_flag("--eval-trace", o.run.eval_trace,
               "with --eval-only: write every episode's observations and waypoints to "
               "OUT/<method>/trace-<planner>.jsonl");
  app.add_flag("--overwrite", o.run.overwrite,
               "replace the results of other settings in OUT/<method> (by default they are "
               "kept and the run is refused)");
  o.compare = app.add_subcommand("compare", "tabulate and draw result files of several runs");
  o.compare->add_option("results", o.compare_files, "results.json files")->required();
  o.compare->add_option("--picture", o.picture, "write a bar chart of success per group (SVG)");
  o.compare->add_option("--table", o.table, "also write the table to this file (markdown)");
  o.compare->add_option(
      "--json", o.table_json,
      "write the rows and each run's evaluations to this file (JSON, no timings)");
  o.sweep = app.add_subcommand(
      "sweep", "run seeds x methods x settings of a sweep file, locally or on SLURM");
  o.sweep->add_option("file", o.sweep_file, "the sweep file (JSON)");
  o.sweep->add_option("--out", o.sweep_out, "the sweep's directory");
  o.sweep->add_option("--launcher", o.launcher, "local (worker processes) or slurm (sbatch)")
      ->check(CLI::IsMember({"local", "slurm"}));
  o.sweep->add_option("--workers", o.workers, "local: worker processes (default: the cores)")
      ->check(CLI::PositiveNumber);
  o.sweep->add_flag("--dry-run", o.dry_run,
                    "write the plan (and the SLURM scripts) into the directory, run nothing");
  o.sweep->add_flag("--wait", o.wait,
                    "slurm: wait for the sweep to end; exit 1 when a job failed (local always "
                    "waits)");
  o.sweep_status = o.sweep->add_subcommand("status", "show the jobs of a sweep directory");
  o.sweep_status->add_option("dir", o.status_dir, "the sweep's directory")->required();
}

/// Prints the table of `files` and draws it when asked (the `compare` subcommand).
template <GoalEnvironment E>
int run_compare(const EnvironmentSpec<E>& spec, const ProgramOptions& o) {
  const auto summaries = summarize_results(o.compare_files, spec.groups_key, with_defaults);
  const std::string table = results_table(summaries, spec.group_label);
  std::printf("%s", table.c_str());
  if (!o.table.empty()) write_file_atomic(o.table, table);
  if (!o.table_json.empty()) write_json(o.table_json, comparison_json(summaries, o.compare_files));
  if (!o.picture.empty()) {
    draw_comparison_svg(o.picture, summaries, spec.group_label);
    std::fprintf(stderr, "%s: wrote %s\n", spec.program.c_str(), o.picture.c_str());
  }
  return 0;
}

/// The `sweep` subcommand: plans the sweep file into its directory (plan.json) and runs it with
/// the launcher, or shows a sweep's state (`sweep status DIR`).
template <GoalEnvironment E>
int run_sweep(const EnvironmentSpec<E>& spec, const Presets& presets, const ProgramOptions& o) {
  namespace fs = std::filesystem;
  if (o.sweep_status->parsed()) {
    const auto [text, done] = sweep_status(o.status_dir);
    std::printf("%s", text.c_str());
    return done ? 0 : 1;
  }
  if (o.sweep_file.empty()) throw std::invalid_argument("sweep: give the sweep file");
  if (o.sweep_out.empty()) throw std::invalid_argument("sweep: give its directory with --out");
  const SweepSpec s = read_sweep(o.sweep_file);
  const SweepPlan plan = plan_sweep(spec, presets, s);
  const fs::path dir = o.sweep_out;
  make_directories(dir);
  // Held from planning to the end of the local launcher: a second launcher in `dir` is refused
  // before it rewrites the plan or the state of the jobs the first one runs.
  const DirectoryLock lock(dir);
  if (fs::exists(dir / "plan.json")) forget_changed_jobs(read_plan(dir / "plan.json"), plan, dir);
  write_json(dir / "plan.json", plan_json(plan));
  write_file_atomic(dir / "sweep.json", read_file(o.sweep_file));
  // The jobs run this program in the sweep directory, goal files as the sweep file gave them.
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  std::fprintf(stderr, "%s sweep: %zu jobs in %s\n", spec.program.c_str(), plan.jobs.size(),
               dir.c_str());
  if (o.launcher == "local") {
    if (o.dry_run) return 0;
    const int workers = o.workers > 0
                            ? o.workers
                            : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
    const int left = run_local(plan, dir, workers, exe, spec.program, &lock);
    std::printf("%s", sweep_status(dir).first.c_str());
    return left == 0 ? 0 : 1;
  }
  const auto scripts = write_slurm_scripts(plan, dir, exe, s.slurm, spec.program);
  if (o.dry_run) {
    for (const auto& script : scripts) std::printf("sbatch %s\n", script.c_str());
    return 0;
  }
  const auto ids = submit_slurm(scripts, dir);
  std::string list;
  for (const auto& id : ids) list += (list.empty() ? "" : " ") + id;
  std::fprintf(stderr, "%s sweep: submitted job arrays %s\n", spec.program.c_str(), list.c_str());
  if (!o.wait) return 0;
  const bool done = wait_slurm(dir, ids);
  std::printf("%s", sweep_status(dir).first.c_str());
  return done ? 0 : 1;
}

/// The main of a pipeline program: parses the options (output in out/<program> by default),
/// resolves the run config, then prints it, runs `compare` or runs the pipeline. Errors, from the
/// command line on, are printed and give exit code 1.
template <GoalEnvironment E>
int pipeline_main(int argc, char** argv, const std::string& title, const std::string& goals_help,
                  const EnvironmentSpec<E>& spec) {
  return run_main(spec.program.c_str(), [&] {
    const Presets presets = Presets::parse(spec.presets, cat(spec.program, "'s built-in presets"));
    CLI::App app{title};
    ProgramOptions o;
    o.run.out = "out/" + spec.program;
    add_program_options(app, o, presets, goals_help);
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      return app.exit(e);
    }
    if (o.compare->parsed()) return run_compare(spec, o);
    if (o.sweep->parsed()) return run_sweep(spec, presets, o);
    install_stop_request();
    for (const auto& [name, value] : o.aliases) o.request.sets.push_back(name + "=" + value);
    o.request.sets.insert(o.request.sets.end(), o.sets.begin(), o.sets.end());
    const RunConfig c = resolve_config(spec.defaults, presets, o.request);
    if (o.print_config) {
      std::printf("%s\n", to_json(c).dump(2).c_str());
      return 0;
    }
    return run_pipeline(spec, c, o.run);
  });
}

}  // namespace gofresh::examples
