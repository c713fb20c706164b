/// @file
/// The Siamese reachability network of GO-FRESH and its fast inference form.
#pragma once

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "gofresh/core/archive.hpp"
#include "gofresh/core/config.hpp"
#include "gofresh/core/fields.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/core/types.hpp"
#include "gofresh/nn/batch_parallel.hpp"
#include "gofresh/nn/mlp.hpp"
#include "gofresh/nn/serialization.hpp"
#include "gofresh/reachability/concepts.hpp"
#include "gofresh/reachability/rnet_config.hpp"

namespace gofresh {

template <Scalar S>
class FoldedRNet;

/// The trainable Siamese RNet: R(a -> b) = C([E(a), E(b)]) - bias.
///
/// E: (Linear -> BatchNorm1d -> Tanh) x (n_layers - 1) -> Linear on the first dims_to_keep
/// observation entries. C: (Linear -> BatchNorm1d -> ReLU) x (comp_n_layers - 1) -> Linear to
/// one logit, on the concatenation [E(a), E(b)] (the order makes it directed), minus a learned
/// scalar bias initialised to 0. The reference's comparator has 2 outputs of which only the
/// first is used; here it has that one. Initialisation is PyTorch's default.
///
/// As in the reference, E(a) and E(b) are two separate passes, so in training mode each side's
/// BatchNorm uses its own batch statistics and the running statistics are updated twice per
/// step (first with a's batch, then b's).
template <Scalar S>
class SiameseRNet {
 public:
  using scalar_type = S;
  using Encoder = nn::MLP<S, nn::Tanh, nn::BatchNorm1d>;
  using Comparator = nn::MLP<S, nn::ReLU, nn::BatchNorm1d>;

  SiameseRNet() = default;

  /// @throws std::invalid_argument for an invalid configuration.
  SiameseRNet(const RNetConfig& config, Rng& rng) : config_(config) {
    config.validate();
    const Index h = config.hidden_size;
    const Index f = config.feat_size;
    encoder_ =
        Encoder({.input_dim = config.dims_to_keep,
                 .hidden = std::vector<Index>(static_cast<std::size_t>(config.n_layers - 1), h),
                 .output_dim = f},
                rng);
    comparator_ = Comparator(
        {.input_dim = 2 * f,
         .hidden = std::vector<Index>(static_cast<std::size_t>(config.comp_n_layers - 1), f),
         .output_dim = 1},
        rng);
    twin_ = encoder_;
    bias_ = Matrix<S>::Zero(1, 1);
    dbias_ = Matrix<S>::Zero(1, 1);
  }

  [[nodiscard]] const RNetConfig& config() const noexcept { return config_; }

  /// Logits R(from_i -> to_i) for a batch of observation pairs (`obs_dim x B` each).
  /// @throws std::invalid_argument on a shape mismatch.
  const RowVector<S>& forward(const Matrix<S>& obs_from, const Matrix<S>& obs_to) {
    GOFRESH_EXPECTS(obs_from.rows() == config_.obs_dim && obs_to.rows() == config_.obs_dim,
                    cat("SiameseRNet: observations have ", obs_from.rows(), " and ", obs_to.rows(),
                        " rows, expected ", config_.obs_dim));
    GOFRESH_EXPECTS(
        obs_from.cols() == obs_to.cols(),
        cat("SiameseRNet: batches of ", obs_from.cols(), " and ", obs_to.cols(), " pairs"));
    const Index f = config_.feat_size;
    // The twin runs the same parameters on the second side, keeping its own activations for
    // backward. In training mode each side normalises with its own batch statistics, so the
    // two passes are independent and run as two work items: whole passes per thread instead
    // of a parallel loop per layer, whose per-layer hand-offs cost more than they save at
    // these sizes. Each pass is computed the same way on any thread count. The twin's item
    // writes the twin's memory itself (its parameters here, its gradients in backward): written
    // by the caller, every line of it would move between cores before the twin's pass (at the
    // maze's sizes the twin's pass took 112 us on a worker against 81 us on the caller; 90 us
    // so).
    const Matrix<S>* sides[2] = {nullptr, nullptr};
    parallel_for(2, [&](Index side) {
      if (side == 0) {
        sides[0] = &encoder_.forward(obs_from.topRows(config_.dims_to_keep));
      } else {
        nn::copy_parameters(twin_, encoder_);
        sides[1] = &twin_.forward(obs_to.topRows(config_.dims_to_keep));
      }
    });
    const Matrix<S>& ea = *sides[0];
    const Matrix<S>& eb = *sides[1];
    // The reference updates the running statistics with a's batch, then b's: the twin's
    // update is redone from the statistics the first pass left.
    if (is_training())
      for (std::size_t i = 0; i < twin_.num_hidden(); ++i)
        twin_.norm(i).rebase_running_statistics(encoder_.norm(i));
    copy_buffers(encoder_, twin_);
    pair_.resize(2 * f, ea.cols());
    pair_.topRows(f) = ea;
    pair_.bottomRows(f) = eb;
    on_caller_if_small([&] { logits_ = comparator_.forward(pair_).row(0).array() - bias_(0, 0); });
    return logits_;
  }

  /// Back-propagates dL/dlogits (1 x B) of the last forward into the parameter gradients.
  void backward(const RowVector<S>& dlogits) {
    const Index f = config_.feat_size;
    dbias_(0, 0) -= dlogits.sum();
    dout_ = dlogits;
    const Matrix<S>* dpair = nullptr;
    on_caller_if_small([&] { dpair = &comparator_.backward(dout_, true); });
    // The two sides' backward passes are independent too (see forward).
    parallel_for(2, [&](Index side) {
      if (side == 0) {
        dside_[0] = dpair->topRows(f);
        encoder_.backward(dside_[0]);
      } else {
        dside_[1] = dpair->bottomRows(f);
        nn::zero_grad(twin_.parameters());
        twin_.backward(dside_[1]);
      }
    });
    // Both sides share the encoder's parameters: sum the twin's gradients into it.
    const auto mine = encoder_.parameters();
    const auto theirs = twin_.parameters();
    for (std::size_t i = 0; i < mine.size(); ++i) *mine[i].grad += *theirs[i].grad;
  }

  void set_training(bool training) {
    encoder_.set_training(training);
    twin_.set_training(training);
    comparator_.set_training(training);
  }
  [[nodiscard]] bool is_training() const noexcept { return comparator_.is_training(); }

  /// Encoder and comparator parameters, then the bias.
  [[nodiscard]] std::vector<nn::Parameter<S>> parameters() {
    std::vector<nn::Parameter<S>> out;
    nn::append_prefixed(out, encoder_.parameters(), "encoder");
    nn::append_prefixed(out, comparator_.parameters(), "comparator");
    out.push_back({&bias_, &dbias_, "bias"});
    return out;
  }
  [[nodiscard]] std::vector<nn::Buffer<S>> buffers() {
    std::vector<nn::Buffer<S>> out;
    nn::append_prefixed(out, encoder_.buffers(), "encoder");
    nn::append_prefixed(out, comparator_.buffers(), "comparator");
    return out;
  }

  [[nodiscard]] Encoder& encoder() noexcept { return encoder_; }
  [[nodiscard]] const Encoder& encoder() const noexcept { return encoder_; }
  [[nodiscard]] Comparator& comparator() noexcept { return comparator_; }
  [[nodiscard]] const Comparator& comparator() const noexcept { return comparator_; }
  [[nodiscard]] S bias() const noexcept { return bias_(0, 0); }

  /// The inference form: BatchNorm folded into the linear layers (running statistics, i.e.
  /// evaluation mode, whatever the current mode) and the comparator's first layer split.
  [[nodiscard]] FoldedRNet<S> fold() const { return FoldedRNet<S>(*this); }

 private:
  // Below this many multiply-adds per pass the comparator runs on the calling thread: each of
  // its layers is several parallel loops (product, batch statistics, normalisation,
  // activation), and at the maze's 32-16-1 sizes their hand-offs cost more than the second
  // thread brings at any batch measured (fwd + bwd at batch 512: 68 us on two threads, 31 us
  // on one; at 8192, 670 against 576), while the walker's 256-128-128-128-1 gains from it
  // from batch 256 (17 M multiply-adds: 855 against 934 us).
  static constexpr Index kComparatorOnCallerBelow = 8'000'000;

  template <class Body>
  void on_caller_if_small(Body&& body) {
    if (comparator_.multiply_adds_per_column() * pair_.cols() < kComparatorOnCallerBelow)
      run_on_caller(body);
    else
      body();
  }

  static void copy_buffers(Encoder& to, Encoder& from) {
    const auto t = to.buffers();
    const auto f = from.buffers();
    for (std::size_t i = 0; i < t.size(); ++i) *t[i].value = *f[i].value;
  }

  RNetConfig config_;
  Encoder encoder_, twin_;
  Comparator comparator_;
  Matrix<S> bias_, dbias_;
  Matrix<S> pair_, dout_, dside_[2];
  RowVector<S> logits_;
};

/// Fast inference form of a SiameseRNet; models FastReachabilityModel.
///
/// Every BatchNorm is folded into the Linear before it (W' = diag(s) W, b' = s b + t), and the
/// comparator's first layer W [e_a; e_b] is split as A e_a + B e_b. Scoring one state against
/// n nodes then reuses A e (or B e) for the state and precomputed B E_nodes (or A E_nodes) for
/// the nodes, so with the maze sizes a pair costs ~50 flops instead of a full comparator pass.
template <Scalar S>
class FoldedRNet {
 public:
  using scalar_type = S;

  FoldedRNet() = default;

  explicit FoldedRNet(const SiameseRNet<S>& net) : config_(net.config()), bias_(net.bias()) {
    const auto& enc = net.encoder();
    for (std::size_t i = 0; i < enc.num_hidden(); ++i)
      enc_.push_back(fold(enc.linear(i), enc.norm(i)));
    enc_.push_back(
        {enc.linear(enc.num_hidden()).weight(), enc.linear(enc.num_hidden()).bias().col(0)});
    const auto& comp = net.comparator();
    const Layer first = fold(comp.linear(0), comp.norm(0));
    const Index f = config_.feat_size;
    a_ = first.w.leftCols(f);
    b_ = first.w.rightCols(f);
    b1_ = first.b;
    for (std::size_t i = 1; i < comp.num_hidden(); ++i)
      comp_.push_back(fold(comp.linear(i), comp.norm(i)));
    const auto& last = comp.linear(comp.num_hidden());
    comp_.push_back({last.weight(), last.bias().col(0).array() - bias_});
  }

  [[nodiscard]] const RNetConfig& config() const noexcept { return config_; }
  [[nodiscard]] Index embedding_dim() const noexcept { return config_.feat_size; }

  /// Embeddings (feat_size x n) of observations (obs_dim x n; the first dims_to_keep rows are
  /// used). Parallel over column chunks; the result does not depend on the thread count.
  template <class Derived>
  [[nodiscard]] Matrix<S> embed(const Eigen::MatrixBase<Derived>& obs) const {
    GOFRESH_EXPECTS(obs.rows() == config_.obs_dim,
                    cat("FoldedRNet::embed: observations have ", obs.rows(), " rows, expected ",
                        config_.obs_dim));
    Matrix<S> out(config_.feat_size, obs.cols());
    nn::for_each_batch_chunk(obs.cols(), [&](Index, Index c0, Index n) {
      Matrix<S> h = obs.middleCols(c0, n).topRows(config_.dims_to_keep).template cast<S>();
      for (std::size_t i = 0; i + 1 < enc_.size(); ++i)
        h = ((enc_[i].w * h).colwise() + enc_[i].b).array().tanh().matrix();
      out.middleCols(c0, n).noalias() = enc_.back().w * h;
      out.middleCols(c0, n).colwise() += enc_.back().b;
    });
    return out;
  }

  /// Logits R(from_i -> to_i) for embedding pairs (feat_size x n each), via the split first
  /// layer.
  [[nodiscard]] RowVector<S> logits(const Matrix<S>& from, const Matrix<S>& to) const {
    GOFRESH_EXPECTS(
        from.rows() == embedding_dim() && to.rows() == embedding_dim() && from.cols() == to.cols(),
        cat("FoldedRNet::logits: embeddings are ", from.rows(), " x ", from.cols(), " and ",
            to.rows(), " x ", to.cols()));
    Matrix<S> h = ((a_ * from + b_ * to).colwise() + b1_).cwiseMax(S(0));
    return head(h);
  }

  /// The plain path: the comparator as one concatenated-input MLP, [A B] [from; to]. Equal to
  /// logits() up to rounding; kept as the naive baseline for benchmarks and tests.
  [[nodiscard]] RowVector<S> logits_concatenated(const Matrix<S>& from, const Matrix<S>& to) const {
    Matrix<S> w(a_.rows(), 2 * embedding_dim());
    w << a_, b_;
    Matrix<S> x(2 * embedding_dim(), from.cols());
    x << from, to;
    Matrix<S> h = ((w * x).colwise() + b1_).cwiseMax(S(0));
    return head(h);
  }

  /// Node embeddings prepared for one-against-many queries.
  ///
  /// The nodes' first-layer contributions A E and B E are stored hidden-unit-major, so scoring
  /// one state against a run of nodes streams through contiguous memory; with the maze's
  /// two-layer comparator the whole pass is a fused add-ReLU-FMA loop over nodes.
  class PreparedNodes {
   public:
    PreparedNodes(const FoldedRNet& net, const Matrix<S>& nodes)
        : net_(&net), as_from_(net.a_ * nodes), as_to_(net.b_ * nodes) {}

    [[nodiscard]] Index num_nodes() const noexcept { return as_to_.cols(); }

    /// The state's key: its side of the first comparator layer's pre-activation, A e + b1
    /// (kOut) or B e + b1 (kIn).
    template <class Derived>
    [[nodiscard]] Vector<S> state_key(const Eigen::MatrixBase<Derived>& e,
                                      Direction direction) const {
      return (direction == Direction::kOut ? net_->a_ * e : net_->b_ * e) + net_->b1_;
    }

    /// out[0 .. end - begin) = logits against nodes [begin, end), given v = state_key(e, d).
    void logits_range(const Vector<S>& v, Direction direction, Index begin, Index end,
                      S* out) const {
      const RowMajor& p = direction == Direction::kOut ? as_to_ : as_from_;
      const Index len = end - begin;
      if (net_->comp_.size() == 1) {
        const Layer& head = net_->comp_.back();
        const S bias = head.b(0);
        for (Index i = 0; i < len; ++i) out[i] = bias;
        for (Index k = 0; k < p.rows(); ++k) {
          const S vk = v(k);
          const S wk = head.w(0, k);
          const S* row = p.row(k).data() + begin;
          for (Index i = 0; i < len; ++i) out[i] += wk * std::max(S(0), vk + row[i]);
        }
        return;
      }
      Matrix<S> h = (p.middleCols(begin, len).colwise() + v).cwiseMax(S(0));
      Eigen::Map<RowVector<S>>(out, len) = net_->head(h);
    }

    /// out (1 x num_nodes) = R(e -> node) for kOut, R(node -> e) for kIn.
    void logits(const Vector<S>& e, Direction direction, RowVector<S>& out) const {
      out.resize(num_nodes());
      logits_range(state_key(e, direction), direction, 0, num_nodes(), out.data());
    }

   private:
    using RowMajor = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const FoldedRNet* net_;
    RowMajor as_from_;  // A E_nodes: the node on the "from" side
    RowMajor as_to_;    // B E_nodes: the node on the "to" side
  };

  /// Precomputes the nodes' first-layer contributions. The FoldedRNet must outlive the result.
  [[nodiscard]] PreparedNodes prepare_nodes(const Matrix<S>& nodes) const {
    GOFRESH_EXPECTS(nodes.rows() == embedding_dim(),
                    cat("FoldedRNet::prepare_nodes: node embeddings have ", nodes.rows(),
                        " rows, expected ", embedding_dim()));
    return PreparedNodes(*this, nodes);
  }

 private:
  struct Layer {
    Matrix<S> w;
    Vector<S> b;
  };

  static Layer fold(const nn::Linear<S>& linear, const nn::BatchNorm1d<S>& norm) {
    const nn::Affine<S> a = norm.fold();
    return {a.scale.asDiagonal() * linear.weight(),
            a.scale.cwiseProduct(linear.bias().col(0)) + a.shift};
  }

  // The comparator after its first layer's ReLU: hidden layers, then the output (bias folded).
  RowVector<S> head(Matrix<S>& h) const {
    for (std::size_t i = 0; i + 1 < comp_.size(); ++i)
      h = ((comp_[i].w * h).colwise() + comp_[i].b).cwiseMax(S(0));
    RowVector<S> out = comp_.back().w * h;
    out.array() += comp_.back().b(0);
    return out;
  }

  RNetConfig config_;
  S bias_ = 0;
  std::vector<Layer> enc_;
  Matrix<S> a_, b_;
  Vector<S> b1_;
  std::vector<Layer> comp_;
};

/// Archive kind of an RNet file.
inline constexpr std::string_view kRNetKind = "gofresh.rnet";

/// Saves an RNet (configuration, parameters, running statistics) to `path`: versioned,
/// checksummed and atomic, with the caller's `label` (see write_archive; archive_label reads
/// it back).
template <Scalar S>
void save_rnet(const std::filesystem::path& path, SiameseRNet<S>& net,
               std::string_view label = {}) {
  ByteWriter out;
  const RNetConfig& c = net.config();
  for (const Index v :
       {c.obs_dim, c.dims_to_keep, c.feat_size, c.hidden_size, c.n_layers, c.comp_n_layers})
    out.write<std::int64_t>(v);
  nn::write_module(out, net);
  write_archive(path, kRNetKind, 1, out, label);
}

/// The label an RNet file was saved with.
/// @throws IoError for a damaged or foreign file.
[[nodiscard]] inline std::string rnet_label(const std::filesystem::path& path) {
  return archive_label(path, kRNetKind, 1);
}

/// Loads an RNet saved by save_rnet (in evaluation mode).
/// @throws IoError naming the file and the field at fault.
template <Scalar S>
[[nodiscard]] SiameseRNet<S> load_rnet(const std::filesystem::path& path) {
  auto archive = read_archive(path, kRNetKind, 1);
  auto& in = archive.payload;
  RNetConfig c;
  for (Index* v :
       {&c.obs_dim, &c.dims_to_keep, &c.feat_size, &c.hidden_size, &c.n_layers, &c.comp_n_layers})
    *v = in.read<std::int64_t>("config");
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    in.fail("config", e.what());
  }
  if (c.hidden_size > 65536 || c.feat_size > 65536 || c.n_layers > 64 || c.comp_n_layers > 64)
    in.fail("config", "implausible layer sizes");
  Rng rng(0);
  SiameseRNet<S> net(c, rng);
  nn::read_module(in, net);
  in.expect_end();
  net.set_training(false);
  return net;
}

}  // namespace gofresh
