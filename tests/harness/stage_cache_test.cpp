#include <catch2/catch.hpp>

#include <cmath>
#include <optional>
#include <string>
#include <type_traits>

#include "harness/stage_cache.hpp"

using gofresh::examples::RunConfig;
using gofresh::examples::StageKeys;

namespace {

// Another valid value of a setting.
template <class V>
void perturb(V& v) {
  if constexpr (std::is_same_v<V, bool>) {
    v = !v;
  } else if constexpr (std::is_enum_v<V>) {
    v = gofresh::examples::enum_names(V{}).back().first == v
            ? gofresh::examples::enum_names(V{}).front().first
            : gofresh::examples::enum_names(V{}).back().first;
  } else if constexpr (gofresh::examples::detail::is_optional<V>::value) {
    v = v ? std::nullopt : std::optional(typename V::value_type{3});
  } else if constexpr (std::is_floating_point_v<V>) {
    v = std::isnan(v) ? V(1e-3) : v * 2 + 1;
  } else if constexpr (std::is_arithmetic_v<V>) {
    v = static_cast<V>(v * 2 + 1);
  } else {
    v += "x";
  }
}

// The config with the setting `name` changed.
RunConfig with_changed(const RunConfig& c, const std::string& name) {
  RunConfig out = c;
  gofresh::examples::for_each_setting(std::as_const(out), [&](const std::string& n, const auto& v) {
    using V = std::decay_t<decltype(v)>;
    if (n == name) perturb(const_cast<V&>(v));
  });
  return out;
}

StageKeys keys_of(const RunConfig& c) {
  return gofresh::examples::stage_keys(c, "umaze", std::nullopt, std::nullopt, 500);
}

struct Changed {
  bool data, rnet, graph, policy, eval;
};

Changed changed(const StageKeys& a, const StageKeys& b) {
  return {a.data != b.data, a.rnet != b.rnet, a.graph != b.graph, a.policy != b.policy,
          a.eval != b.eval};
}

}  // namespace

TEST_CASE("stage_keys: a setting changes its own stage's key and those below, never one above",
          "[harness][cache]") {
  for (const std::string method : {"gofresh", "her", "oracle"}) {
    RunConfig base;
    base.policy.method = method;
    const StageKeys before = keys_of(base);
    const bool on_rnet = method == "gofresh";
    for (const auto& name : gofresh::examples::setting_names()) {
      // Another method is tested below; the goal file enters by its content (next test).
      if (name == "policy.method" || name == "eval.goals") continue;
      INFO(method << ": " << name);
      const Changed c = changed(before, keys_of(with_changed(base, name)));
      const std::string stage = name.substr(0, name.find('.'));
      if (stage == "seed" || stage == "data") {
        CHECK(c.eval);
        CHECK(c.data);
        CHECK(c.rnet);
        CHECK(c.graph);
        CHECK(c.policy);
      } else if (stage == "rnet" || stage == "graph") {
        CHECK(c.eval);  // the planner's memory
        CHECK(!c.data);
        CHECK(c.rnet == (stage == "rnet"));
        CHECK(c.graph);
        CHECK(c.policy == on_rnet);  // the HER family trains without the memory
      } else if (stage == "policy") {
        CHECK(!c.data);
        CHECK(!c.rnet);
        CHECK(!c.graph);
        const bool other_family =
            (method == "gofresh" &&
             (name.starts_with("policy.hindsight.") || name == "policy.oracle_scale")) ||
            (method == "her" &&
             (name.starts_with("policy.gofresh.") || name == "policy.oracle_scale")) ||
            (method == "oracle" &&
             (name.starts_with("policy.gofresh.") || name.starts_with("policy.hindsight.")));
        CHECK(c.policy == !other_family);
        CHECK(c.eval == !other_family);
      } else {
        REQUIRE(stage == "eval");
        CHECK(c.eval);
        CHECK(!c.data);
        CHECK(!c.rnet);
        CHECK(!c.graph);
        CHECK(!c.policy);
      }
    }
  }
}

TEST_CASE("stage_keys: settings added later enter the keys only away from their defaults",
          "[harness][cache]") {
  // Runs made before data.layout, data.collection, graph.paths, graph.cached_targets and
  // graph.connect_candidates and graph.connect_reversed existed keep their keys, and so their RNet,
  // graph and policy files.
  RunConfig c;
  const StageKeys k = keys_of(c);
  CHECK_FALSE(k.data["generated"].contains("layout"));
  CHECK_FALSE(k.data["generated"].contains("collection"));
  CHECK_FALSE(k.graph["graph"].contains("paths"));
  CHECK_FALSE(k.graph["graph"].contains("cached_targets"));
  CHECK_FALSE(k.graph["graph"].contains("connect_candidates"));
  CHECK_FALSE(k.graph["graph"].contains("connect_reversed"));
  c.graph.paths = gofresh::PathStorage::kOnDemand;
  CHECK(keys_of(c).graph["graph"]["paths"] == "on_demand");
  c.graph.connect_candidates = 2;
  CHECK(keys_of(c).graph["graph"]["connect_candidates"] == 2);
  c.graph.connect_reversed = true;
  CHECK(keys_of(c).graph["graph"]["connect_reversed"] == true);
}

TEST_CASE("stage_keys: the method is part of the policy's key", "[harness][cache]") {
  RunConfig a, b;
  b.policy.method = "rnet-only";
  CHECK(keys_of(a).graph == keys_of(b).graph);
  CHECK(keys_of(a).policy != keys_of(b).policy);
}

TEST_CASE("stage_keys: loaded data is its content, the goals their digest", "[harness][cache]") {
  RunConfig c;
  c.data.dir = "data/maze";
  const auto a = gofresh::examples::stage_keys(c, "umaze", std::string("abc"), std::nullopt, 500);
  const auto b = gofresh::examples::stage_keys(c, "umaze", std::string("abd"), std::nullopt, 500);
  CHECK(a.data != b.data);
  RunConfig more = c;
  more.data.episodes = 7;  // not what loaded data is made of
  CHECK(gofresh::examples::stage_keys(more, "umaze", std::string("abc"), std::nullopt, 500).rnet ==
        a.rnet);
  RunConfig moved = c;
  moved.eval.goals = "elsewhere/goals.csv";
  const auto g1 =
      gofresh::examples::stage_keys(c, "umaze", std::string("abc"), std::string("g"), 9);
  const auto g2 =
      gofresh::examples::stage_keys(moved, "umaze", std::string("abc"), std::string("g"), 9);
  CHECK(g1.eval == g2.eval);  // the same goals at another path
  CHECK(gofresh::examples::stage_keys(c, "umaze", std::string("abc"), std::string("h"), 9).eval !=
        g1.eval);
  CHECK(gofresh::examples::stage_keys(c, "pusher", std::string("abc"), std::nullopt, 500).data !=
        a.data);
}
