// custom_storage: a graph memory on a storage of one's own.
//
//   custom_storage [EPISODES [RNET_EPOCHS]]   (defaults 200 5)
//
// Any type that models GraphStorage (num_vertices, num_edges, out_edges as any forward range of
// heads in a fixed order, has_edge) with 32-bit ids and is constructible from the builder's
// AdjacencyList holds the memory's topology: here a sorted edge list with a binary-search
// has_edge, in place of the built-in CSRGraph. The memory is the same graph whatever the storage
// (tests/graph/any_storage_test.cpp has std::set, std::list and implicit 64-bit storages).
#include <gofresh/gofresh.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <span>
#include <utility>
#include <vector>

namespace {

// Edges (u, v) sorted by u then v, with the first edge of each vertex.
class EdgeListStorage {
 public:
  EdgeListStorage() = default;
  explicit EdgeListStorage(const gofresh::AdjacencyList& g) : first_(1, 0) {
    for (gofresh::Vertex u = 0; u < g.num_vertices(); ++u) {
      for (const gofresh::Vertex v : g.out_edges(u)) heads_.push_back(v);
      first_.push_back(static_cast<std::int64_t>(heads_.size()));
    }
  }
  [[nodiscard]] gofresh::Vertex num_vertices() const {
    return static_cast<gofresh::Vertex>(first_.size() - 1);
  }
  [[nodiscard]] std::int64_t num_edges() const { return static_cast<std::int64_t>(heads_.size()); }
  [[nodiscard]] std::span<const gofresh::Vertex> out_edges(gofresh::Vertex u) const {
    const auto b = static_cast<std::size_t>(first_[static_cast<std::size_t>(u)]);
    const auto e = static_cast<std::size_t>(first_[static_cast<std::size_t>(u) + 1]);
    return {heads_.data() + b, e - b};
  }
  [[nodiscard]] bool has_edge(gofresh::Vertex u, gofresh::Vertex v) const {
    const auto heads = out_edges(u);
    return std::binary_search(heads.begin(), heads.end(), v);
  }

 private:
  std::vector<std::int64_t> first_{0};
  std::vector<gofresh::Vertex> heads_;
};

static_assert(gofresh::check_graph_storage<EdgeListStorage>());

}  // namespace

int main(int argc, char** argv) try {
  using namespace gofresh;
  const Index episodes = argc > 1 ? std::atol(argv[1]) : 200;
  const Index rnet_epochs = argc > 2 ? std::atol(argv[2]) : 5;

  const EpisodeDataset data =
      envs::generate_umaze_dataset({.episodes = episodes, .length = 500, .seed = 0});
  Rng rng(0);
  SiameseRNet<float> rnet(envs::umaze_rnet_config(), rng);
  (void)train_rnet(rnet, data, PairSampler(data, {.tau_reach = 5}),
                   {.epochs = rnet_epochs, .train_pairs = 100000, .val_pairs = 10000});
  const FoldedRNet<float> model = rnet.fold();

  const BasicReachabilityGraph<EdgeListStorage> mine =
      build_graph<EdgeListStorage>(model, data, {.capacity = 1000});
  const ReachabilityGraph csr = build_graph(model, data, {.capacity = 1000});
  bool same = mine.num_nodes() == csr.num_nodes() && mine.num_edges() == csr.num_edges();
  for (Vertex u = 0; same && u < csr.num_nodes(); ++u) {
    const auto a = mine.out_edges(u), b = csr.out_edges(u);
    same = std::equal(a.begin(), a.end(), b.begin(), b.end());
  }
  std::printf("edge-list memory: %d nodes, %lld edges; the same graph as CSRGraph's: %s\n",
              mine.num_nodes(), static_cast<long long>(mine.num_edges()), same ? "yes" : "NO");
  // Everything on the memory works on it: hop counts, graph distances between dataset states,
  // the transitions behind an edge.
  const auto heads = mine.out_edges(0);
  if (!heads.empty())
    std::printf(
        "node 0 -> node %d: %zu dataset transitions behind it; d_g(first state, last "
        "state) = %d hops\n",
        heads[0], mine.transitions_behind(0, heads[0]).size(),
        static_cast<int>(mine.graph_distance(0, data.num_states() - 1)));
  return same ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "custom_storage: error: %s\n", e.what());
  return 1;
}
