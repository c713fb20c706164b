/// @file
/// Umbrella header: the whole library except the MuJoCo environments.
#pragma once

#include "gofresh/version.hpp"

#include "gofresh/core/archive.hpp"
#include "gofresh/core/checksum.hpp"
#include "gofresh/core/clock.hpp"
#include "gofresh/core/config.hpp"
#include "gofresh/core/fields.hpp"
#include "gofresh/core/file.hpp"
#include "gofresh/core/floating_point.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/core/rng_io.hpp"
#include "gofresh/core/thread_pool.hpp"
#include "gofresh/core/types.hpp"

#include "gofresh/data/action_range.hpp"
#include "gofresh/data/collect.hpp"
#include "gofresh/data/episode_dataset.hpp"
#include "gofresh/data/observation_normalizer.hpp"
#include "gofresh/data/replay_buffer.hpp"

#include "gofresh/envs/point_umaze.hpp"
#include "gofresh/envs/umaze_goals.hpp"
#include "gofresh/envs/umaze_graph_quality.hpp"

#include "gofresh/graph/adjacency_list.hpp"
#include "gofresh/graph/builder.hpp"
#include "gofresh/graph/concepts.hpp"
#include "gofresh/graph/csr.hpp"
#include "gofresh/graph/diagnostics.hpp"
#include "gofresh/graph/graph.hpp"
#include "gofresh/graph/graph_file.hpp"
#include "gofresh/graph/memory_query.hpp"
#include "gofresh/graph/path_storage.hpp"
#include "gofresh/graph/planner.hpp"
#include "gofresh/graph/quality.hpp"
#include "gofresh/graph/reachability_graph.hpp"
#include "gofresh/graph/scc.hpp"
#include "gofresh/graph/shortest_paths.hpp"
#include "gofresh/graph/single_source_paths.hpp"

#include "gofresh/io/csv.hpp"
#include "gofresh/io/dataset_files.hpp"
#include "gofresh/io/npy.hpp"
#include "gofresh/io/npz.hpp"
#include "gofresh/io/zip.hpp"

#include "gofresh/nn/activations.hpp"
#include "gofresh/nn/adam.hpp"
#include "gofresh/nn/batch_norm.hpp"
#include "gofresh/nn/batch_parallel.hpp"
#include "gofresh/nn/concepts.hpp"
#include "gofresh/nn/linear.hpp"
#include "gofresh/nn/mlp.hpp"
#include "gofresh/nn/parameter.hpp"
#include "gofresh/nn/serialization.hpp"

#include "gofresh/reachability/concepts.hpp"
#include "gofresh/reachability/node_query.hpp"
#include "gofresh/reachability/pair_sampler.hpp"
#include "gofresh/reachability/rnet.hpp"
#include "gofresh/reachability/rnet_config.hpp"
#include "gofresh/reachability/trainer.hpp"

#include "gofresh/relabel/actionable_models.hpp"
#include "gofresh/relabel/concepts.hpp"
#include "gofresh/relabel/graph_reward.hpp"
#include "gofresh/relabel/hindsight.hpp"
#include "gofresh/relabel/oracle.hpp"

#include "gofresh/rl/concepts.hpp"
#include "gofresh/rl/evaluation.hpp"
#include "gofresh/rl/goal_gain.hpp"
#include "gofresh/rl/networks.hpp"
#include "gofresh/rl/offline_trainer.hpp"
#include "gofresh/rl/sac.hpp"
#include "gofresh/rl/tanh_gaussian.hpp"

// Linked with gofresh::precompiled (which defines GOFRESH_PRECOMPILED), the float pipeline's
// heaviest templates come compiled from the library.
#if defined(GOFRESH_PRECOMPILED)
#include "gofresh/precompiled.hpp"
#endif
