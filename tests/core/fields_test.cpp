#include <catch2/catch.hpp>

#include <gofresh/core/fields.hpp>
#include <gofresh/graph/builder.hpp>
#include <gofresh/graph/planner.hpp>
#include <gofresh/reachability/pair_sampler.hpp>
#include <gofresh/reachability/rnet.hpp>
#include <gofresh/reachability/trainer.hpp>
#include <gofresh/relabel/graph_reward.hpp>
#include <gofresh/relabel/hindsight.hpp>
#include <gofresh/rl/evaluation.hpp>
#include <gofresh/rl/networks.hpp>
#include <gofresh/rl/offline_trainer.hpp>
#include <gofresh/rl/sac.hpp>

#include <set>
#include <string>
#include <typeinfo>

namespace {

// Every field of T is named once by for_each_field: whatever is made from a config (the
// programs' cache keys) then changes with every setting.
template <class T>
void check_names_every_field() {
  INFO(typeid(T).name());
  CHECK(gofresh::named_field_count<T>() == gofresh::field_count<T>());
  std::set<std::string> names;
  for_each_field(T{}, [&](const char* name, const auto&) { names.insert(name); });
  CHECK(names.size() == gofresh::field_count<T>());
}

struct Three {
  int a = 0;
  double b = 0;
  bool c = false;
};

}  // namespace

TEST_CASE("field_count: counts an aggregate's fields", "[core][fields]") {
  CHECK(gofresh::field_count<Three>() == 3);
  CHECK(gofresh::field_count<gofresh::GraphBuilderConfig>() == 13);
}

TEST_CASE("for_each_field: every config names all of its fields", "[core][fields]") {
  check_names_every_field<gofresh::GraphBuilderConfig>();
  check_names_every_field<gofresh::RNetTrainerConfig>();
  check_names_every_field<gofresh::PairSamplerConfig>();
  check_names_every_field<gofresh::RNetConfig>();
  check_names_every_field<gofresh::SACConfig>();
  check_names_every_field<gofresh::OfflineTrainerConfig>();
  check_names_every_field<gofresh::GoFreshConfig>();
  check_names_every_field<gofresh::HindsightConfig>();
  check_names_every_field<gofresh::EvaluationConfig>();
  check_names_every_field<gofresh::TanhGaussianConfig>();
  check_names_every_field<gofresh::GoalNetworkConfig>();
  check_names_every_field<gofresh::GraphPlannerConfig>();
}
