/// @file
/// The goal-conditioned replay buffer, refilled from the offline dataset every epoch.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/data/episode_dataset.hpp"

namespace gofresh {

/// Where a slot came from, for diagnostics and tests: a tag that each relabeler defines for its
/// own slots (GoFreshSlot, HindsightSlot, OracleSlot). kMain, 0, is a sampled transition with
/// a sampled goal; what other values mean is up to the relabeler that wrote the buffer.
enum class SlotKind : std::uint8_t {
  kMain = 0,  ///< the sampled transition with the sampled goal
};

/// One goal-conditioned transition (s, a, g, r, s', done). States and goals are dataset state
/// indices (goals are always dataset states: sampled states, path nodes' states, next
/// states), so a slot costs 8 + 8 + 8 + 4 + 1 + 1 bytes plus 4 bytes per action entry
/// (41 bytes for the maze), instead of three copied observations.
struct Slot {
  std::int64_t state = 0;
  std::int64_t next_state = 0;
  std::int64_t goal = 0;
  float reward = 0;
  bool done = false;
  SlotKind kind = SlotKind::kMain;
};

/// A minibatch in `dim x batch` layout.
template <Scalar S>
struct TransitionBatch {
  Matrix<S> obs, action, goal, next_obs;
  RowVector<S> reward, not_done;
};

/// Fixed-capacity buffer of goal-conditioned transitions over an EpisodeDataset.
class ReplayBuffer {
 public:
  /// @pre `data` outlives the buffer, whose slots index into it (a temporary does not compile).
  /// @throws std::invalid_argument for a non-positive capacity or action size.
  template <class D>
  requires AnyTemporary<D> ReplayBuffer(D&&, Index)
  = delete;
  ReplayBuffer(const EpisodeDataset& data, Index capacity)
      : data_(&data),
        capacity_(capacity),
        act_dim_(data.act_dim()),
        slots_(static_cast<std::size_t>(capacity)),
        actions_(static_cast<std::size_t>(capacity * data.act_dim())) {
    GOFRESH_EXPECTS(capacity >= 1, cat("ReplayBuffer: capacity must be >= 1, got ", capacity));
  }

  [[nodiscard]] Index capacity() const noexcept { return capacity_; }
  [[nodiscard]] Index act_dim() const noexcept { return act_dim_; }
  [[nodiscard]] const EpisodeDataset& dataset() const noexcept { return *data_; }

  [[nodiscard]] const Slot& slot(Index i) const { return slots_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] Slot& slot(Index i) { return slots_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] std::span<const float> action(Index i) const {
    return {actions_.data() + static_cast<std::size_t>(i * act_dim_),
            static_cast<std::size_t>(act_dim_)};
  }
  [[nodiscard]] std::span<float> action(Index i) {
    return {actions_.data() + static_cast<std::size_t>(i * act_dim_),
            static_cast<std::size_t>(act_dim_)};
  }

  /// Gathers `indices` into a batch (observations from the dataset).
  template <Scalar S>
  void gather(std::span<const Index> indices, TransitionBatch<S>& out) const {
    const auto n = static_cast<Index>(indices.size());
    const Index d = data_->obs_dim();
    out.obs.resize(d, n);
    out.next_obs.resize(d, n);
    out.goal.resize(d, n);
    out.action.resize(act_dim_, n);
    out.reward.resize(n);
    out.not_done.resize(n);
    for (Index k = 0; k < n; ++k) {
      const Index i = indices[static_cast<std::size_t>(k)];
      const Slot& s = slot(i);
      out.obs.col(k) = data_->observation(s.state).template cast<S>();
      out.next_obs.col(k) = data_->observation(s.next_state).template cast<S>();
      out.goal.col(k) = data_->observation(s.goal).template cast<S>();
      const auto a = action(i);
      for (Index j = 0; j < act_dim_; ++j)
        out.action(j, k) = static_cast<S>(a[static_cast<std::size_t>(j)]);
      out.reward(k) = static_cast<S>(s.reward);
      out.not_done(k) = s.done ? S(0) : S(1);
    }
  }

  /// A uniform minibatch over all slots (with replacement).
  template <Scalar S>
  void sample(Rng& rng, Index batch_size, TransitionBatch<S>& out) const {
    std::vector<Index> indices(static_cast<std::size_t>(batch_size));
    for (auto& i : indices) i = uniform_int(rng, 0, capacity_ - 1);
    gather(std::span<const Index>(indices), out);
  }

 private:
  const EpisodeDataset* data_;
  Index capacity_;
  Index act_dim_;
  std::vector<Slot> slots_;
  std::vector<float> actions_;  // capacity x act_dim, slot-major
};

/// Writes consecutive slots of one range of a ReplayBuffer; `full()` once the range is used up
/// (a sample that does not fit is cut short).
class SlotWriter {
 public:
  SlotWriter(ReplayBuffer& buffer, Index begin, Index end)
      : buffer_(&buffer), next_(begin), end_(end) {}

  [[nodiscard]] bool full() const noexcept { return next_ >= end_; }

  /// Writes a slot whose action is the dataset action of transition `transition`; returns
  /// false (and writes nothing) when full.
  bool write(const Slot& s, std::int64_t transition) {
    if (full()) return false;
    buffer_->slot(next_) = s;
    const auto a = buffer_->dataset().action(transition);
    auto out = buffer_->action(next_);
    for (std::size_t j = 0; j < out.size(); ++j) out[j] = a(static_cast<Index>(j));
    ++next_;
    return true;
  }

  /// Writes a slot with an explicit action.
  bool write(const Slot& s, std::span<const float> action) {
    if (full()) return false;
    buffer_->slot(next_) = s;
    auto out = buffer_->action(next_);
    std::copy(action.begin(), action.end(), out.begin());
    ++next_;
    return true;
  }

  /// Writes a slot whose action the caller fills in: returns the slot's action (zeros), or an
  /// empty span (and writes nothing) when full.
  [[nodiscard]] std::span<float> write_for_action(const Slot& s) {
    if (full()) return {};
    buffer_->slot(next_) = s;
    auto out = buffer_->action(next_);
    std::fill(out.begin(), out.end(), 0.f);
    ++next_;
    return out;
  }

  /// Index of the next slot to be written.
  [[nodiscard]] Index position() const noexcept { return next_; }

 private:
  ReplayBuffer* buffer_;
  Index next_;
  Index end_;
};

}  // namespace gofresh
