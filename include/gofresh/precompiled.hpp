/// @file
/// The float pipeline's heaviest templates, compiled once in the optional library
/// gofresh::precompiled. Link that target in place of gofresh::gofresh and every translation
/// unit that includes gofresh.hpp (or this header) declares them `extern template` and leaves
/// their code to the library: a unit with the whole pipeline then compiles in a fraction of the
/// time and memory (README.md, "Using it", has the measurements). What a unit calls on these
/// classes must be defined out of the class to be left out in full: an in-class member is inline,
/// and the compiler instantiates it (for inlining) before it drops it, so the heavy entry points
/// (SAC::update, the trainer's epoch) are defined out of their classes. The code is the same; only
/// where it is compiled changes, with the library's flags (build it with yours, e.g.
/// -march=native, for the same speed).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "gofresh/data/episode_dataset.hpp"
#include "gofresh/graph/builder.hpp"
#include "gofresh/graph/csr.hpp"
#include "gofresh/reachability/pair_sampler.hpp"
#include "gofresh/reachability/rnet.hpp"
#include "gofresh/reachability/trainer.hpp"
#include "gofresh/relabel/graph_reward.hpp"
#include "gofresh/rl/networks.hpp"
#include "gofresh/rl/offline_trainer.hpp"
#include "gofresh/rl/sac.hpp"

// The library's one source defines GOFRESH_PRECOMPILE_DEFINITIONS to make the definitions.
#if defined(GOFRESH_PRECOMPILE_DEFINITIONS)
#define GOFRESH_PRECOMPILED_TEMPLATE template
#else
#define GOFRESH_PRECOMPILED_TEMPLATE extern template
#endif

namespace gofresh {

GOFRESH_PRECOMPILED_TEMPLATE class SiameseRNet<float>;
GOFRESH_PRECOMPILED_TEMPLATE class FoldedRNet<float>;
GOFRESH_PRECOMPILED_TEMPLATE std::vector<RNetEpoch> train_rnet<float>(
    SiameseRNet<float>&, const EpisodeDataset&, const PairSampler&, const RNetTrainerConfig&,
    const std::function<void(const RNetEpoch&)>&);
GOFRESH_PRECOMPILED_TEMPLATE BasicReachabilityGraph<CSRGraph>
build_graph<CSRGraph, FoldedRNet<float>>(const FoldedRNet<float>&, const EpisodeDataset&,
                                         const GraphBuilderConfig&,
                                         const std::function<void(const std::string&)>&);
GOFRESH_PRECOMPILED_TEMPLATE class GaussianActor<float>;
GOFRESH_PRECOMPILED_TEMPLATE class TwinCritic<float>;
GOFRESH_PRECOMPILED_TEMPLATE class SAC<GaussianActor<float>, TwinCritic<float>>;
GOFRESH_PRECOMPILED_TEMPLATE Matrix<float> embed_states<FoldedRNet<float>>(const FoldedRNet<float>&,
                                                                           const EpisodeDataset&);
GOFRESH_PRECOMPILED_TEMPLATE class GoFreshRelabeler<FoldedRNet<float>, CSRGraph>;
GOFRESH_PRECOMPILED_TEMPLATE class OfflineTrainer<SAC<GaussianActor<float>, TwinCritic<float>>,
                                                  GoFreshRelabeler<FoldedRNet<float>, CSRGraph>>;

}  // namespace gofresh

#undef GOFRESH_PRECOMPILED_TEMPLATE
