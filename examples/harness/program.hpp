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
  std::string picture;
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
}

/// Prints the table of `files` and draws it when asked (the `compare` subcommand).
template <GoalEnvironment E>
int run_compare(const EnvironmentSpec<E>& spec, const ProgramOptions& o) {
  const auto summaries = summarize_results(o.compare_files, spec.groups_key);
  std::printf("%s", results_table(summaries, spec.group_label).c_str());
  if (!o.picture.empty()) {
    draw_comparison_svg(o.picture, summaries, spec.group_label);
    std::fprintf(stderr, "%s: wrote %s\n", spec.program.c_str(), o.picture.c_str());
  }
  return 0;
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
