#include <catch2/catch.hpp>

#include <set>
#include <string>

#include "harness/run_config.hpp"

using Catch::Matchers::Contains;
using gofresh::examples::RunConfig;

TEST_CASE("RunConfig: every setting has one dotted name, and JSON gives it back",
          "[harness][config]") {
  const auto names = gofresh::examples::setting_names();
  const std::set<std::string> unique(names.begin(), names.end());
  CHECK(unique.size() == names.size());
  CHECK(unique.contains("policy.gofresh.rnet_weight"));
  CHECK(unique.contains("eval.planner.nearest_candidates"));
  CHECK(unique.contains("policy.networks.gaussian.log_std_min"));
  CHECK(unique.contains("seed"));

  RunConfig c;
  c.policy.gofresh.rnet_weight = 7.5;
  c.eval.planner.nearest_candidates = 4;
  c.graph.overflow = gofresh::NodeOverflow::kStop;
  c.data.dir = "some/where";
  c.seed = 18446744073709551615ULL;
  const nlohmann::json j = gofresh::examples::to_json(c);
  CHECK(j["policy"]["sac"]["policy_lr"] == "nan");  // JSON has no NaN
  CHECK(j["graph"]["overflow"] == "stop");
  const RunConfig back = gofresh::examples::from_json<RunConfig>(j, "test");
  CHECK(gofresh::examples::to_json(back) == j);
  CHECK(back.eval.planner.nearest_candidates == 4);
  CHECK(back.seed == c.seed);
  CHECK(std::isnan(back.policy.sac.policy_lr));
}

TEST_CASE("set_setting: reads each kind of setting and names what it refuses",
          "[harness][config]") {
  RunConfig c;
  using gofresh::examples::set_setting;
  set_setting(c, "policy.gofresh.rnet_weight", "10");
  set_setting(c, "policy.gofresh.subgoals", "false");
  set_setting(c, "rnet.trainer.epochs", "3");
  set_setting(c, "eval.planner.on_stall", "next_waypoint");
  set_setting(c, "eval.planner.nearest_candidates", "0");
  set_setting(c, "data.dir", "d");
  set_setting(c, "seed", "5");
  CHECK(c.policy.gofresh.rnet_weight == 10.0);
  CHECK(!c.policy.gofresh.subgoals);
  CHECK(c.rnet.trainer.epochs == 3);
  CHECK(c.eval.planner.on_stall == gofresh::PlannerStall::kNextWaypoint);
  CHECK(c.eval.planner.nearest_candidates == 0);
  CHECK(c.data.dir == "d");
  CHECK(c.seed == 5);
  set_setting(c, "eval.planner.nearest_candidates", "default");
  CHECK(!c.eval.planner.nearest_candidates.has_value());

  CHECK_THROWS_WITH(set_setting(c, "policy.gofresh.rnet_wieght", "1"),
                    Contains("'policy.gofresh.rnet_wieght' is not a setting"));
  CHECK_THROWS_WITH(set_setting(c, "policy.gofresh", "1"), Contains("is not a setting"));
  CHECK_THROWS_WITH(set_setting(c, "policy.gofresh.subgoals", "maybe"),
                    Contains("policy.gofresh.subgoals=maybe: expected true or false"));
  CHECK_THROWS_WITH(set_setting(c, "rnet.trainer.epochs", "3.5"),
                    Contains("rnet.trainer.epochs=3.5: expected an integer"));
  CHECK_THROWS_WITH(set_setting(c, "seed", "-1"), Contains("seed=-1: expected an integer >= 0"));
  CHECK_THROWS_WITH(set_setting(c, "eval.planner.on_stall", "wait"),
                    Contains("expected one of goal, next_waypoint"));
  CHECK_THROWS_WITH(set_setting(c, "policy.sac.alpha", "1e-320"),
                    Contains("policy.sac.alpha=1e-320: outside the range a float holds"));
  CHECK_THROWS_WITH(set_setting(c, "policy.sac.alpha", "1e999"), Contains("outside the range"));
  CHECK_THROWS_WITH(set_setting(c, "policy.sac.alpha", "high"), Contains("expected a number"));
}

TEST_CASE("apply_json: a partial config sets what it names and nothing else", "[harness][config]") {
  RunConfig c;
  const RunConfig defaults;
  gofresh::examples::apply_json(
      c, nlohmann::json::parse(R"({"policy": {"sac": {"gamma": 0.5}}, "seed": 2})"), "f.json");
  CHECK(c.policy.sac.gamma == 0.5);
  CHECK(c.seed == 2);
  CHECK(c.policy.sac.lr == defaults.policy.sac.lr);
  CHECK_THROWS_WITH(
      gofresh::examples::apply_json(
          c, nlohmann::json::parse(R"({"policy": {"sac": {"gama": 0.5}}})"), "f.json"),
      Contains("f.json: 'policy.sac.gama' is not a setting"));
  CHECK_THROWS_WITH(
      gofresh::examples::apply_json(
          c, nlohmann::json::parse(R"({"policy": {"sac": {"gamma": "high"}}})"), "f.json"),
      Contains("expected a number"));
  CHECK_THROWS_WITH(gofresh::examples::apply_json(
                        c, nlohmann::json::parse(R"({"data": {"episodes": 2.5}})"), "f.json"),
                    Contains("f.json: data.episodes: expected an integer, got 2.5"));
  CHECK_THROWS_WITH(
      gofresh::examples::apply_json(c, nlohmann::json::parse(R"({"policy": 3})"), "f.json"),
      Contains("f.json: 'policy' must be an object"));
}

TEST_CASE("validate: names the setting at fault", "[harness][config]") {
  const std::vector<std::string> methods = {"gofresh", "her"};
  RunConfig c;
  CHECK_NOTHROW(gofresh::examples::validate(c, methods));
  c.eval.mode = "sometimes";
  CHECK_THROWS_WITH(gofresh::examples::validate(c, methods), Contains("eval.mode: 'sometimes'"));
  c = RunConfig{};
  c.policy.sac.gamma = 2;
  CHECK_THROWS_WITH(gofresh::examples::validate(c, methods),
                    Contains("policy.sac: ") && Contains("gamma must be in [0, 1]"));
  c = RunConfig{};
  c.policy.method = "ppo";
  CHECK_THROWS_WITH(gofresh::examples::validate(c, methods),
                    Contains("policy.method: 'ppo' is not a method (gofresh, her)"));
}
