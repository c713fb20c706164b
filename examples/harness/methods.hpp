// The methods of the paper's comparison and ablations, and what each one makes of a run config.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <gofresh/core/config.hpp>

#include "run_config.hpp"

namespace gofresh::examples {

/// kOracle is an upper bound, not a method of the paper: SAC with GO-FRESH's settings on the
/// environment's dense ground-truth distance as reward.
enum class Method { kGoFresh, kHER, kHERU, kAM, kRNetOnly, kUndirected, kOracle };

inline const std::vector<std::string>& method_names() {
  static const std::vector<std::string> names = {"gofresh",   "her",        "heru",  "am",
                                                 "rnet-only", "undirected", "oracle"};
  return names;
}

/// @throws std::invalid_argument naming an unknown method.
inline Method parse_method(const std::string& name) {
  const auto& names = method_names();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<Method>(i);
  throw std::invalid_argument(cat("unknown method '", name, "'"));
}

inline std::string method_name(Method m) { return method_names()[static_cast<std::size_t>(m)]; }

/// GO-FRESH and its ablations use the RNet (and its graph); the HER family does not.
inline bool uses_rnet(Method m) {
  return m == Method::kGoFresh || m == Method::kRNetOnly || m == Method::kUndirected;
}

/// The family whose hyper-parameters a method takes from a preset, as the reference's configs
/// split them: "ours" (GO-FRESH, its ablations and the oracle bound) or "baseline" (the HER
/// family).
inline std::string method_family(Method m) {
  return uses_rnet(m) || m == Method::kOracle ? "ours" : "baseline";
}

/// What the method itself fixes, over the preset's values: RNet-only rewards without the graph,
/// sub-goals or edges; the undirected ablation trains an undirected RNet and graph.
inline void apply_method(RunConfig& c, Method m) {
  c.policy.method = method_name(m);
  if (m == Method::kRNetOnly) {
    c.policy.gofresh.reward = GoFreshReward::kRNetOnly;
    c.policy.gofresh.subgoals = false;
    c.policy.gofresh.edges = false;
  }
  if (m == Method::kUndirected) {
    c.rnet.sampler.directed = false;
    c.graph.directed = false;
  }
}

}  // namespace gofresh::examples
