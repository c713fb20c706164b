#include <catch2/catch.hpp>

#include <filesystem>
#include <map>
#include <set>
#include <string>

#include <gofresh/core/archive.hpp>
#include <gofresh/envs/umaze_goals.hpp>

#include "harness/sweep.hpp"

using Catch::Matchers::Contains;
using gofresh::examples::SweepJob;
using gofresh::examples::SweepPlan;

namespace {

namespace fs = std::filesystem;

const gofresh::examples::Presets& maze_presets() {
  static const auto p =
      gofresh::examples::Presets::read(std::string(GOFRESH_PRESETS_DIR) + "/umaze.json");
  return p;
}

gofresh::examples::EnvironmentSpec<gofresh::envs::UMazeGoalEnv> maze_spec() {
  gofresh::examples::EnvironmentSpec<gofresh::envs::UMazeGoalEnv> spec;
  spec.program = "umaze";
  return spec;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::map<std::string, const SweepJob*> by_id(const SweepPlan& plan) {
  std::map<std::string, const SweepJob*> m;
  for (const auto& j : plan.jobs) m[j.id] = &j;
  return m;
}

}  // namespace

TEST_CASE("plan_sweep: stage jobs shared by key, each job after its dependencies",
          "[harness][sweep]") {
  gofresh::examples::SweepSpec s;
  s.preset = "tiny";
  s.seeds = {0, 1};
  s.methods = {"gofresh", "her", "undirected"};
  s.grid = {{"policy.gofresh.rnet_weight", {"1", "10"}}};
  s.evaluations = {{.planner = "none", .goals = ""}};
  const SweepPlan plan = gofresh::examples::plan_sweep(maze_spec(), maze_presets(), s);
  std::map<std::string, int> kinds;
  for (const auto& j : plan.jobs) ++kinds[j.kind];
  // Per seed one directed and one undirected RNet and graph, whatever the grid and the method.
  CHECK(kinds["rnet"] == 4);
  CHECK(kinds["graph"] == 4);
  // gofresh and undirected per seed and weight; HER once per seed (the weight is GO-FRESH's).
  CHECK(kinds["policy"] == 2 * 2 * 2 + 2);
  CHECK(kinds["eval"] == kinds["policy"]);
  CHECK(kinds["compare"] == 1);
  // Dependencies come first in the plan, and name jobs of it.
  std::set<std::string> seen;
  const auto jobs = by_id(plan);
  for (const auto& j : plan.jobs) {
    for (const auto& d : j.deps) {
      INFO(j.id << " after " << d);
      CHECK(seen.contains(d));
    }
    seen.insert(j.id);
    if (j.kind == "graph") CHECK(jobs.at(j.deps.at(0))->kind == "rnet");
    if (j.kind == "policy") CHECK(jobs.at(j.deps.at(0))->kind == "graph");
    if (j.kind == "eval") CHECK(jobs.at(j.deps.at(0))->kind == "policy");
  }
  CHECK(jobs.at("compare")->deps.size() ==
        static_cast<std::size_t>(kinds["policy"] + kinds["eval"]));
  // Every job shares the cache; the evaluation is of its policy's directory.
  for (const auto& j : plan.jobs)
    if (j.kind != "compare")
      CHECK(std::find(j.args.begin(), j.args.end(), "--cache") != j.args.end());
  const SweepJob& eval = *jobs.at("eval-rnet_weight=10-s1-gofresh-eval-none");
  CHECK(std::find(eval.args.begin(), eval.args.end(), "runs/rnet_weight=10-s1") != eval.args.end());
  CHECK(eval.results == std::vector<std::string>{"runs/rnet_weight=10-s1/gofresh/eval-none.json"});
  // The plan is the same when made again, and read back from its file.
  const auto dir = fresh_dir("gofresh_sweep_plan");
  gofresh::examples::write_json(dir / "plan.json", gofresh::examples::plan_json(plan));
  CHECK(
      gofresh::examples::plan_json(gofresh::examples::read_plan(dir / "plan.json")) ==
      gofresh::examples::plan_json(gofresh::examples::plan_sweep(maze_spec(), maze_presets(), s)));
}

TEST_CASE("plan_sweep: the HER family alone needs no memory unless evaluated with the planner",
          "[harness][sweep]") {
  gofresh::examples::SweepSpec s;
  s.methods = {"her"};
  s.set = {"eval.mode=none"};
  const SweepPlan plain = gofresh::examples::plan_sweep(maze_spec(), maze_presets(), s);
  CHECK(plain.jobs.size() == 2);  // the policy and compare
  s.evaluations = {{.planner = "graph", .goals = ""}};
  const SweepPlan planned = gofresh::examples::plan_sweep(maze_spec(), maze_presets(), s);
  CHECK(planned.jobs.size() == 5);  // rnet, graph, policy, eval, compare
  s.set = {"policy.sac.alpha=1e-999"};
  CHECK_THROWS_WITH(gofresh::examples::plan_sweep(maze_spec(), maze_presets(), s),
                    Contains("policy.sac.alpha=1e-999"));
}

TEST_CASE("plan_sweep: a grid over evaluation settings trains each policy once",
          "[harness][sweep]") {
  gofresh::examples::SweepSpec s;
  s.preset = "tiny";
  s.seeds = {0, 1};
  s.methods = {"gofresh"};
  s.grid = {{"eval.planner.lookahead", {"1", "3"}}};
  s.evaluations = {{.planner = "both", .goals = ""}, {.planner = "none", .goals = ""}};
  const SweepPlan plan = gofresh::examples::plan_sweep(maze_spec(), maze_presets(), s);
  std::map<std::string, int> kinds;
  for (const auto& j : plan.jobs) ++kinds[j.kind];
  CHECK(kinds["policy"] == 2);
  // Per seed: lookahead 3 with the preset's mode (both, as the first evaluation asks: once),
  // and planner none, the same for both lookaheads (once).
  CHECK(kinds["eval"] == 2 * 2);
  const auto jobs = by_id(plan);
  const SweepJob& l3 = *jobs.at("eval-lookahead=3-s1-gofresh-eval-none-and-graph-L3-X30");
  CHECK(l3.deps == std::vector<std::string>{"policy-lookahead=1-s1-gofresh"});
  CHECK(std::find(l3.args.begin(), l3.args.end(), "runs/lookahead=1-s1") != l3.args.end());
  CHECK(std::find(l3.args.begin(), l3.args.end(), "eval.planner.lookahead=3") != l3.args.end());
  CHECK(l3.results ==
        std::vector<std::string>{"runs/lookahead=1-s1/gofresh/eval-none-and-graph-L3-X30.json"});
}

TEST_CASE("forget_changed_jobs: a grown sweep reruns its compare, not its done runs",
          "[harness][sweep]") {
  const auto dir = fresh_dir("gofresh_sweep_grown");
  gofresh::examples::SweepSpec s;
  s.preset = "tiny";
  s.methods = {"gofresh"};
  const SweepPlan before = gofresh::examples::plan_sweep(maze_spec(), maze_presets(), s);
  fs::create_directories(dir / "state");
  for (const auto& j : before.jobs)
    gofresh::write_file_atomic(dir / "state" / (j.id + ".done"), "0\n");
  s.methods = {"gofresh", "her"};
  const SweepPlan after = gofresh::examples::plan_sweep(maze_spec(), maze_presets(), s);
  gofresh::examples::forget_changed_jobs(before, after, dir);
  for (const auto& j : before.jobs) {
    INFO(j.id);
    CHECK(gofresh::examples::job_state(dir, j.id) == (j.kind == "compare" ? "" : "done"));
  }
  CHECK(gofresh::examples::job_state(dir, "policy-base-s0-her").empty());
}

TEST_CASE("read_sweep: names the field at fault", "[harness][sweep]") {
  const auto dir = fresh_dir("gofresh_sweep_file");
  auto with = [&](const std::string& text) {
    gofresh::write_file_atomic(dir / "s.json", text);
    return gofresh::examples::read_sweep(dir / "s.json");
  };
  const auto s = with(R"({"preset": "tiny", "seeds": [3, 4], "methods": ["her"],
                         "grid": {"policy.sac.alpha": [0.01, 0.05]},
                         "evaluations": [{"planner": "graph"}], "slurm": {"mem": "8G"}})");
  CHECK(s.seeds == std::vector<std::uint64_t>{3, 4});
  CHECK(s.grid.at(0).second == std::vector<std::string>{"0.01", "0.05"});
  CHECK(s.slurm.mem == "8G");
  CHECK_THROWS_WITH(with(R"({"seed": [1]})"), Contains("s.json: 'seed' is not one of"));
  CHECK_THROWS_WITH(with(R"({"seeds": [-1]})"), Contains("'seeds': -1 is not an integer >= 0"));
  CHECK_THROWS_WITH(with(R"({"methods": ["ppo"]})"), Contains("'methods': unknown method 'ppo'"));
  CHECK_THROWS_WITH(with(R"({"evaluations": [{"planner": "always"}]})"),
                    Contains("'evaluations.planner': 'always'"));
  CHECK_THROWS_WITH(with(R"({"slurm": {"cpus": 2}})"), Contains("'slurm.cpus'"));
  CHECK_THROWS_WITH(with("[1]"), Contains("a sweep file is a JSON object"));
}

TEST_CASE("run_local: runs in dependency order, stops the dependents of a failure, and resumes",
          "[harness][sweep]") {
  const auto dir = fresh_dir("gofresh_sweep_local");
  auto sh = [](const std::string& id, const std::string& script, std::vector<std::string> deps) {
    return SweepJob{id, "policy", {"-c", script}, std::move(deps), {}};
  };
  const SweepPlan plan{{sh("a", "echo a >> ran_a", {}),
                        sh("b", "echo b >> ran_b; test -e fixed", {}),
                        sh("c", "test -e ran_b && echo c >> ran_c", {"b"}),
                        sh("d", "test -e ran_a && echo d >> ran_d", {"a"})}};
  gofresh::examples::write_json(dir / "plan.json", gofresh::examples::plan_json(plan));
  auto lines = [&](const char* file) {
    if (!fs::exists(dir / file)) return 0;
    const std::string text = gofresh::read_file(dir / file);
    return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  };
  CHECK(gofresh::examples::run_local(plan, dir, 2, "/bin/sh", "test") == 2);
  CHECK(lines("ran_a") == 1);
  CHECK(lines("ran_d") == 1);
  CHECK(lines("ran_c") == 0);  // after a failure: never started
  CHECK(gofresh::examples::job_state(dir, "b") == "failed");
  const auto [text, done] = gofresh::examples::sweep_status(dir);
  CHECK(!done);
  CHECK_THAT(text, Contains("1 failed") && Contains("  b: "));
  // Fixed, the sweep resumes: the failed job and its dependents run, the done ones do not.
  gofresh::write_file_atomic(dir / "fixed", "");
  CHECK(gofresh::examples::run_local(plan, dir, 1, "/bin/sh", "test") == 0);
  CHECK(lines("ran_a") == 1);
  CHECK(lines("ran_b") == 2);
  CHECK(lines("ran_c") == 1);
  CHECK(gofresh::examples::sweep_status(dir).second);
  // A job left running by a launcher that was killed is not started twice.
  const SweepPlan more{{sh("e", "echo e >> ran_e", {})}};
  gofresh::write_file_atomic(dir / "state" / "e.running", std::to_string(::getpid()) + "\n");
  CHECK_THROWS_WITH(gofresh::examples::run_local(more, dir, 1, "/bin/sh", "test"),
                    Contains("job e is still running"));
  gofresh::write_file_atomic(dir / "state" / "e.running", "999999999\n");  // no such process
  CHECK(gofresh::examples::run_local(more, dir, 1, "/bin/sh", "test") == 0);
  CHECK(lines("ran_e") == 1);
}

TEST_CASE("write_slurm_scripts: one array per kind, run in the sweep directory",
          "[harness][sweep]") {
  const auto dir = fresh_dir("gofresh_sweep_slurm");
  const SweepPlan plan{{{"r", "rnet", {"--out", "it's here"}, {}, {}},
                        {"p1", "policy", {"x"}, {"r"}, {}},
                        {"p2", "policy", {"y"}, {"r"}, {}}}};
  gofresh::examples::SweepSpec::Slurm slurm;
  slurm.cpus_per_task = 2;
  const auto scripts =
      gofresh::examples::write_slurm_scripts(plan, dir, "/usr/bin/prog", slurm, "umaze");
  REQUIRE(scripts.size() == 2);
  CHECK(scripts[0].filename() == "rnet.sh");
  const std::string policy = gofresh::read_file(scripts[1]);
  CHECK_THAT(policy, Contains("#SBATCH --array=0-1") && Contains("#SBATCH --cpus-per-task=2") &&
                         Contains("#SBATCH --requeue") && Contains("--signal=B:USR1@120") &&
                         Contains("scontrol requeue"));
  CHECK(gofresh::read_file(dir / "slurm" / "rnet.jobs") == "r '--out' 'it'\\''s here'\n");
}
