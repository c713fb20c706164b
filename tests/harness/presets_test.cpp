#include <catch2/catch.hpp>

#include <fstream>
#include <string>

#include <gofresh/core/archive.hpp>

#include "harness/presets.hpp"
#include "harness/run_request.hpp"

using Catch::Matchers::Contains;
using gofresh::examples::Method;
using gofresh::examples::Presets;
using gofresh::examples::RunConfig;
using gofresh::examples::RunRequest;

namespace {

Presets presets_of(const std::string& env) {
  return Presets::read(std::string(GOFRESH_PRESETS_DIR) + "/" + env + ".json");
}

RunConfig resolve(const Presets& p, const std::string& preset, const std::string& method,
                  std::vector<std::string> sets = {}) {
  sets.insert(sets.begin(), "policy.method=" + method);
  return gofresh::examples::resolve_config(RunConfig{}, p,
                                           {.preset = preset, .config_file = "", .sets = sets});
}

}  // namespace

TEST_CASE("presets: every preset of every program resolves to a valid config for every method",
          "[harness][presets]") {
  for (const std::string env : {"umaze", "pusher", "walker"}) {
    const Presets p = presets_of(env);
    CHECK(p.contains(p.default_name()));
    for (const auto& name : p.names()) {
      CHECK(!p.about(name).empty());
      for (const auto& method : gofresh::examples::method_names()) {
        INFO(env << " " << name << " " << method);
        CHECK_NOTHROW(resolve(p, name, method));
      }
    }
  }
}

TEST_CASE(
    "presets: paper holds the reference's values per method family; small departs where "
    "it measured better",
    "[harness][presets]") {
  const Presets maze = presets_of("umaze");
  const RunConfig ours = resolve(maze, "paper", "gofresh");
  CHECK(ours.policy.sac.gamma == 0.9);
  CHECK(ours.policy.sac.alpha == 0.05);
  CHECK(ours.policy.sac.lr == 3e-4);
  CHECK(ours.policy.gofresh.reward_scale == 0.1);
  CHECK(ours.policy.gofresh.rnet_weight == 1.0);
  CHECK(ours.policy.gofresh.temperature == 1.0);
  CHECK(!ours.policy.normalize_observations);
  CHECK(ours.policy.networks.relative_goal_dims == 0);
  CHECK(ours.policy.trainer.epochs == 1001);
  CHECK(ours.policy.trainer.batch_size == 2048);
  CHECK(ours.data.episodes == 10000);
  const RunConfig her = resolve(maze, "paper", "her");
  CHECK(her.policy.sac.gamma == 0.99);
  CHECK(her.policy.sac.alpha == 0.01);
  CHECK(her.policy.sac.lr == 1e-4);
  CHECK(her.policy.hindsight.reward_scale == 1.0);

  // small: a later preset's config overrides an earlier one's family values.
  const RunConfig small = resolve(maze, "small", "gofresh");
  CHECK(small.policy.sac.alpha == 0.01);
  CHECK(small.policy.sac.gamma == 0.9);
  CHECK(small.policy.gofresh.rnet_weight == 10.0);
  CHECK(small.policy.gofresh.temperature == 4.0);
  CHECK(small.policy.normalize_observations);
  CHECK(small.policy.networks.relative_goal_dims == 2);
  CHECK(small.policy.trainer.epochs == 120);
  CHECK(small.policy.trainer.updates_per_epoch == 1000);
  CHECK(resolve(maze, "small", "her").policy.networks.relative_goal_dims == 2);
  CHECK(resolve(maze, "tiny", "gofresh").data.episodes == 100);
  CHECK(resolve(maze, "", "gofresh").policy.trainer.epochs == 120);  // the default: small

  CHECK(resolve(presets_of("pusher"), "paper", "gofresh").policy.gofresh.rnet_weight == 100.0);
  CHECK(resolve(presets_of("walker"), "paper", "her").policy.hindsight.reward_scale == 10.0);
  CHECK(resolve(presets_of("walker"), "paper", "gofresh").graph.capacity == 10000);
}

TEST_CASE("resolve_config: the method fixes its own settings, --set overrides everything",
          "[harness][presets]") {
  const Presets maze = presets_of("umaze");
  const RunConfig rnet_only = resolve(maze, "small", "rnet-only");
  CHECK(rnet_only.policy.gofresh.reward == gofresh::GoFreshReward::kRNetOnly);
  CHECK(!rnet_only.policy.gofresh.subgoals);
  const RunConfig undirected = resolve(maze, "small", "undirected");
  CHECK(!undirected.rnet.sampler.directed);
  CHECK(!undirected.graph.directed);
  CHECK(resolve(maze, "small", "gofresh").graph.directed);
  const RunConfig set =
      resolve(maze, "small", "rnet-only",
              {"policy.gofresh.subgoals=true", "policy.sac.alpha=0.2", "policy.sac.alpha=0.3"});
  CHECK(set.policy.gofresh.subgoals);
  CHECK(set.policy.sac.alpha == 0.3);  // the last one wins
  CHECK_THROWS_WITH(resolve(maze, "huge", "gofresh"),
                    Contains("--preset huge: neither a preset (") && Contains("small"));
  CHECK_THROWS_WITH(resolve(maze, "small", "gofresh", {"policy.sac.alpha"}),
                    Contains("expected NAME=VALUE"));
}

TEST_CASE("resolve_config: a config file, or a results file, is the run it holds",
          "[harness][presets]") {
  const Presets maze = presets_of("umaze");
  const auto dir = std::filesystem::temp_directory_path() / "gofresh_presets_test";
  std::filesystem::create_directories(dir);
  RunConfig ran = resolve(maze, "tiny", "her", {"seed=9", "policy.sac.alpha=0.25"});
  const nlohmann::json results = {{"config", gofresh::examples::to_json(ran)},
                                  {"policy", {{"method", "her"}}}};
  gofresh::write_file_atomic(dir / "results.json", results.dump());
  const RunConfig again = gofresh::examples::resolve_config(
      RunConfig{}, maze,
      {.preset = "", .config_file = (dir / "results.json").string(), .sets = {}});
  CHECK(gofresh::examples::to_json(again) == gofresh::examples::to_json(ran));
  gofresh::write_file_atomic(dir / "partial.json",
                             R"({"policy": {"gofresh": {"rnet_weight": 3}}})");
  const RunConfig partial = gofresh::examples::resolve_config(
      RunConfig{}, maze,
      {.preset = "small", .config_file = (dir / "partial.json").string(), .sets = {"seed=4"}});
  CHECK(partial.policy.gofresh.rnet_weight == 3.0);
  CHECK(partial.policy.gofresh.temperature == 4.0);
  CHECK(partial.seed == 4);
  gofresh::write_file_atomic(dir / "bad.json", R"({"policy": {"gofresh": {"weight": 3}}})");
  CHECK_THROWS_WITH(gofresh::examples::resolve_config(
                        RunConfig{}, maze,
                        {.preset = "", .config_file = (dir / "bad.json").string(), .sets = {}}),
                    Contains("bad.json: 'policy.gofresh.weight' is not a setting"));
}

TEST_CASE("Presets: a malformed presets file is refused with the entry named",
          "[harness][presets]") {
  CHECK_THROWS_WITH(Presets::parse("{", "p.json"), Contains("p.json: not valid JSON"));
  CHECK_THROWS_WITH(Presets::parse(R"({"default": "a", "presets": {}})", "p.json"),
                    Contains("p.json: no 'presets' object"));
  CHECK_THROWS_WITH(Presets::parse(R"({"default": "b", "presets": {"a": {}}})", "p.json"),
                    Contains("'default' must name one of its presets"));
  CHECK_THROWS_WITH(
      Presets::parse(
          R"({"default": "a", "presets": {"a": {"inherits": "b"}, "b": {"inherits": "a"}}})",
          "p.json"),
      Contains("inherits from itself"));
  CHECK_THROWS_WITH(
      Presets::parse(R"({"default": "a", "presets": {"a": {"inherits": "c"}}})", "p.json"),
      Contains("p.json: no preset 'c'"));
  CHECK_THROWS_WITH(
      Presets::parse(R"({"default": "a", "presets": {"a": {"confg": {}}}})", "p.json"),
      Contains("presets.a.confg is not one of"));
  const Presets family =
      Presets::parse(R"({"default": "a", "presets": {"a": {"methods": {"ourz": {}}}}})", "p.json");
  RunConfig c;
  CHECK_THROWS_WITH(family.apply(c, "a", Method::kGoFresh),
                    Contains("p.json: presets.a.methods.ourz is neither a method family"));
}
