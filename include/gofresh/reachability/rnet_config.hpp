/// @file
/// RNetConfig: the reachability network's architecture.
#pragma once

#include "gofresh/core/config.hpp"
#include "gofresh/core/types.hpp"

namespace gofresh {

/// Architecture of the RNet (paper appendix; go_fresh/rnet/model.py of facebookresearch/go-fresh).
/// Each environment's preset lives beside it: envs::umaze_rnet_config(),
/// mujoco::pusher_rnet_config(), mujoco::walker_rnet_config().
struct RNetConfig {
  Index obs_dim = 7;        ///< size of the observations given to the network
  Index dims_to_keep = 3;   ///< the encoder sees the first dims_to_keep entries
  Index feat_size = 16;     ///< embedding size F
  Index hidden_size = 64;   ///< encoder width H
  Index n_layers = 3;       ///< encoder Linear layers
  Index comp_n_layers = 2;  ///< comparator Linear layers (hidden width F)

  /// @throws std::invalid_argument naming the first bad field.
  void validate() const {
    GOFRESH_EXPECTS(obs_dim >= 1, cat("RNetConfig: obs_dim must be >= 1, got ", obs_dim));
    GOFRESH_EXPECTS(dims_to_keep >= 1 && dims_to_keep <= obs_dim,
                    cat("RNetConfig: dims_to_keep must be in [1, obs_dim = ", obs_dim, "], got ",
                        dims_to_keep));
    GOFRESH_EXPECTS(feat_size >= 1, cat("RNetConfig: feat_size must be >= 1, got ", feat_size));
    GOFRESH_EXPECTS(hidden_size >= 1,
                    cat("RNetConfig: hidden_size must be >= 1, got ", hidden_size));
    GOFRESH_EXPECTS(n_layers >= 2, cat("RNetConfig: n_layers must be >= 2, got ", n_layers));
    GOFRESH_EXPECTS(comp_n_layers >= 2,
                    cat("RNetConfig: comp_n_layers must be >= 2, got ", comp_n_layers));
  }

  friend bool operator==(const RNetConfig&, const RNetConfig&) = default;
};

/// Calls f(name, value) for every field of `c` (see core/fields.hpp).
template <class F>
void for_each_field(const RNetConfig& c, F&& f) {
  f("obs_dim", c.obs_dim);
  f("dims_to_keep", c.dims_to_keep);
  f("feat_size", c.feat_size);
  f("hidden_size", c.hidden_size);
  f("n_layers", c.n_layers);
  f("comp_n_layers", c.comp_n_layers);
}

}  // namespace gofresh
