/// @file
/// Per-dimension standardisation of observations for the policy networks (not in the paper or
/// the reference, whose networks read raw observations).
#pragma once

#include <cmath>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/data/episode_dataset.hpp"

namespace gofresh {

/// Maps an observation x to (x - offset) * scale, dimension by dimension.
///
/// fit() takes the offset and scale from a dataset's states: the mean and 1 / standard
/// deviation, and for a dimension that does not vary (a standard deviation below `kFlat`, such
/// as the kinematic maze's velocities) offset 0 and scale 1, so it passes unchanged. Raw maze
/// positions span about 28 units: the policy heads' first Tanh layer saturates on them at
/// initialisation, and unit-scale inputs are the usual remedy.
struct ObservationNormalizer {
  /// Below this standard deviation a dimension is left as it is.
  static constexpr double kFlat = 1e-6;

  Vector<float> offset;  ///< per dimension
  Vector<float> scale;   ///< per dimension, > 0

  /// The identity on `dims` dimensions.
  [[nodiscard]] static ObservationNormalizer identity(Index dims) {
    return {Vector<float>::Zero(dims), Vector<float>::Ones(dims)};
  }

  /// Mean and standard deviation of every state of `data`, in double precision.
  /// @throws std::invalid_argument for an empty dataset.
  [[nodiscard]] static ObservationNormalizer fit(const EpisodeDataset& data) {
    GOFRESH_EXPECTS(!data.empty(), "ObservationNormalizer::fit: the dataset has no episodes");
    const auto obs = data.observations();
    const Index d = obs.rows();
    const double n = static_cast<double>(obs.cols());
    std::vector<double> sum(static_cast<std::size_t>(d), 0.0);
    std::vector<double> sq(static_cast<std::size_t>(d), 0.0);
    for (Index s = 0; s < obs.cols(); ++s)
      for (Index i = 0; i < d; ++i)
        sum[static_cast<std::size_t>(i)] += static_cast<double>(obs(i, s));
    for (Index s = 0; s < obs.cols(); ++s)
      for (Index i = 0; i < d; ++i) {
        const double c = static_cast<double>(obs(i, s)) - sum[static_cast<std::size_t>(i)] / n;
        sq[static_cast<std::size_t>(i)] += c * c;
      }
    ObservationNormalizer z = identity(d);
    for (Index i = 0; i < d; ++i) {
      const double sd = std::sqrt(sq[static_cast<std::size_t>(i)] / n);
      if (sd < kFlat) continue;
      z.offset(i) = static_cast<float>(sum[static_cast<std::size_t>(i)] / n);
      z.scale(i) = static_cast<float>(1.0 / sd);
    }
    return z;
  }

  [[nodiscard]] Index dims() const noexcept { return offset.size(); }

  /// The observations in the columns of `obs`, standardised.
  /// @throws std::invalid_argument if the row count is not dims().
  [[nodiscard]] Matrix<float> operator()(const Matrix<float>& obs) const {
    GOFRESH_EXPECTS(obs.rows() == dims(), cat("ObservationNormalizer: observations have ",
                                              obs.rows(), " rows, expected ", dims()));
    return ((obs.colwise() - offset).array().colwise() * scale.array()).matrix();
  }

  /// A copy of `data` with standardised observations (the same episodes, actions and simulator
  /// states, so state and transition indices carry over).
  /// @throws std::invalid_argument if the dimensions differ.
  [[nodiscard]] EpisodeDataset normalized(const EpisodeDataset& data) const {
    GOFRESH_EXPECTS(data.obs_dim() == dims(),
                    cat("ObservationNormalizer: the dataset has ", data.obs_dim(),
                        " dimensions, expected ", dims()));
    std::vector<Index> begin;
    begin.reserve(static_cast<std::size_t>(data.num_episodes() + 1));
    for (Index e = 0; e < data.num_episodes(); ++e) begin.push_back(data.episode_state_begin(e));
    begin.push_back(data.num_states());
    return EpisodeDataset::from_arrays(
        (*this)(Matrix<float>(data.observations())), Matrix<float>(data.actions()),
        data.has_sim_states() ? Matrix<float>(data.sim_states()) : Matrix<float>(),
        std::move(begin));
  }
};

}  // namespace gofresh
