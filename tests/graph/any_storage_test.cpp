// Storages other than a sorted span of 32-bit ids (sets, unsorted lists, implicit graphs with
// 64-bit ids), single-source and weighted paths, on-demand all-pairs answers, and a
// 100,000-node memory.
#include <catch2/catch.hpp>

#include <gofresh/core/parallel.hpp>
#include <gofresh/core/random.hpp>
#include <gofresh/graph/adjacency_list.hpp>
#include <gofresh/graph/builder.hpp>
#include <gofresh/graph/csr.hpp>
#include <gofresh/graph/graph_file.hpp>
#include <gofresh/graph/scc.hpp>
#include <gofresh/graph/shortest_paths.hpp>
#include <gofresh/graph/single_source_paths.hpp>

#include <cstdint>
#include <filesystem>
#include <limits>
#include <list>
#include <ranges>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "support/graph_toys.hpp"
#include "support/temp_dir.hpp"
#include "support/toy_data.hpp"

using gofresh::AdjacencyList;
using gofresh::CSRGraph;
using gofresh::Vertex;

namespace {

// Heads in std::set: sorted, not contiguous.
class SetStorage {
 public:
  SetStorage() = default;
  template <gofresh::GraphStorage G>
  explicit SetStorage(const G& g) : out_(static_cast<std::size_t>(g.num_vertices())) {
    for (Vertex u = 0; u < g.num_vertices(); ++u)
      for (const auto v : g.out_edges(u)) out_[static_cast<std::size_t>(u)].insert(v);
    for (const auto& s : out_) edges_ += static_cast<std::int64_t>(s.size());
  }
  [[nodiscard]] Vertex num_vertices() const { return static_cast<Vertex>(out_.size()); }
  [[nodiscard]] std::int64_t num_edges() const { return edges_; }
  [[nodiscard]] const std::set<Vertex>& out_edges(Vertex u) const {
    return out_[static_cast<std::size_t>(u)];
  }
  [[nodiscard]] bool has_edge(Vertex u, Vertex v) const { return out_edges(u).contains(v); }

 private:
  std::vector<std::set<Vertex>> out_;
  std::int64_t edges_ = 0;
};

// Heads in std::list, in decreasing order: neither sorted increasing nor random access.
class ListStorage {
 public:
  ListStorage() = default;
  template <gofresh::GraphStorage G>
  explicit ListStorage(const G& g) : out_(static_cast<std::size_t>(g.num_vertices())) {
    for (Vertex u = 0; u < g.num_vertices(); ++u)
      for (const auto v : g.out_edges(u)) {
        out_[static_cast<std::size_t>(u)].push_front(v);
        ++edges_;
      }
  }
  [[nodiscard]] Vertex num_vertices() const { return static_cast<Vertex>(out_.size()); }
  [[nodiscard]] std::int64_t num_edges() const { return edges_; }
  [[nodiscard]] const std::list<Vertex>& out_edges(Vertex u) const {
    return out_[static_cast<std::size_t>(u)];
  }
  [[nodiscard]] bool has_edge(Vertex u, Vertex v) const {
    for (const Vertex w : out_edges(u))
      if (w == v) return true;
    return false;
  }

 private:
  std::vector<std::list<Vertex>> out_;
  std::int64_t edges_ = 0;
};

// An implicit graph with 64-bit ids: a W x H grid whose cells step right and down, and up
// where the column is even; nothing is stored, out_edges is a view computed on each call.
class ImplicitGrid {
 public:
  using vertex_type = std::int64_t;
  ImplicitGrid(std::int64_t w, std::int64_t h) : w_(w), h_(h) {}
  [[nodiscard]] std::int64_t num_vertices() const { return w_ * h_; }
  [[nodiscard]] auto out_edges(std::int64_t u) const {
    return std::views::iota(0, 3) |
           std::views::filter([this, u](int k) { return head(u, k) >= 0; }) |
           std::views::transform([this, u](int k) { return head(u, k); });
  }
  [[nodiscard]] std::int64_t num_edges() const {
    std::int64_t m = 0;
    for (std::int64_t u = 0; u < num_vertices(); ++u) m += std::ranges::distance(out_edges(u));
    return m;
  }
  [[nodiscard]] bool has_edge(std::int64_t u, std::int64_t v) const {
    for (int k = 0; k < 3; ++k)
      if (head(u, k) == v) return true;
    return false;
  }

 private:
  // Head k of u (0: right, 1: down, 2: up in even columns), or -1.
  [[nodiscard]] std::int64_t head(std::int64_t u, int k) const {
    const std::int64_t x = u % w_, y = u / w_;
    if (k == 0) return x + 1 < w_ ? u + 1 : -1;
    if (k == 1) return y + 1 < h_ ? u + w_ : -1;
    return x % 2 == 0 && y > 0 ? u - w_ : -1;
  }
  std::int64_t w_, h_;
};

static_assert(gofresh::check_graph_storage<SetStorage>());
static_assert(gofresh::check_graph_storage<ListStorage>());
static_assert(gofresh::check_graph_storage<ImplicitGrid>());
static_assert(std::same_as<gofresh::vertex_id_t<ImplicitGrid>, std::int64_t>);
static_assert(gofresh::MemoryGraphStorage<ListStorage>);
static_assert(!gofresh::MemoryGraphStorage<ImplicitGrid>);

template <class A, class B>
void require_same_paths(const A& a, const B& b) {
  REQUIRE(a.num_vertices() == b.num_vertices());
  for (Vertex t = 0; t < a.num_vertices(); ++t)
    for (Vertex s = 0; s < a.num_vertices(); ++s) {
      REQUIRE(a.hops(s, t) == b.hops(s, t));
      REQUIRE(a.next_hop(s, t) == b.next_hop(s, t));
    }
}

// A W x H grid of 4-neighbours, one-way to the right in every third row.
CSRGraph grid(Vertex w, Vertex h) {
  std::vector<std::pair<Vertex, Vertex>> edges;
  for (Vertex y = 0; y < h; ++y)
    for (Vertex x = 0; x < w; ++x) {
      const Vertex u = y * w + x;
      if (x + 1 < w) {
        edges.emplace_back(u, u + 1);
        if (y % 3 != 0) edges.emplace_back(u + 1, u);
      }
      if (y + 1 < h) {
        edges.emplace_back(u, u + w);
        edges.emplace_back(u + w, u);
      }
    }
  return CSRGraph(w * h, std::move(edges));
}

}  // namespace

TEST_CASE("Any storage: sets, unsorted lists and implicit graphs freeze, split and route alike",
          "[graph][storage][paths]") {
  gofresh::Rng rng(21);
  const AdjacencyList adj = gofresh::test::random_graph(rng, 60, 240);
  const CSRGraph csr(adj);
  const SetStorage set(adj);
  const ListStorage list(adj);
  // Frozen into CSR, every storage gives the same sorted topology.
  for (const CSRGraph& frozen : {CSRGraph(set), CSRGraph(list)}) {
    CHECK(frozen.offsets() == csr.offsets());
    CHECK(frozen.targets() == csr.targets());
  }
  CHECK(gofresh::sorted_out_edges(list, 7) == gofresh::sorted_out_edges(csr, 7));
  // Components and all answers, including which of several equally short paths is taken.
  const auto comps = gofresh::strongly_connected_components(csr);
  CHECK(gofresh::strongly_connected_components(set).label == comps.label);
  CHECK(gofresh::strongly_connected_components(list).label == comps.label);
  CHECK(gofresh::reachable_from(list, 3) == gofresh::reachable_from(csr, 3));
  const gofresh::ShortestPaths<> table(csr);
  require_same_paths(gofresh::ShortestPaths<>(list), table);
  require_same_paths(gofresh::ShortestPaths<>(set), table);
  for (Vertex r = 0; r < 60; r += 7) {
    const auto from = gofresh::paths_from(list, r);
    const auto to = gofresh::paths_to(list, r);
    for (Vertex v = 0; v < 60; ++v) {
      const auto h = table.hops(v, r);
      CHECK(to.distance[static_cast<std::size_t>(v)] ==
            (h == table.kUnreachable ? to.kUnreachable : h));
      CHECK(to.path(v) == table.path(v, r));
      CHECK(from.distance[static_cast<std::size_t>(v)] ==
            gofresh::paths_from(csr, r).distance[static_cast<std::size_t>(v)]);
      const auto p = from.path(v);
      if (!p.empty()) {
        CHECK(p.front() == r);
        CHECK(p.back() == v);
        for (std::size_t k = 0; k + 1 < p.size(); ++k) CHECK(csr.has_edge(p[k], p[k + 1]));
      }
    }
  }
}

TEST_CASE("Any storage: an implicit graph with 64-bit ids", "[graph][storage][paths]") {
  const ImplicitGrid g(9, 7);
  const gofresh::BasicCSRGraph<std::int64_t> frozen(g);
  CHECK(frozen.num_vertices() == 63);
  CHECK(frozen.num_edges() == g.num_edges());
  // Right and down are always open, so the bottom-right corner is reached in x + y steps...
  const auto to_corner = gofresh::paths_to(g, std::int64_t{62});
  for (std::int64_t u = 0; u < 63; ++u)
    CHECK(to_corner.distance[static_cast<std::size_t>(u)] ==
          static_cast<std::uint32_t>((8 - u % 9) + (6 - u / 9)));
  // ...and the top row only through even columns, which lead up.
  const auto from_corner = gofresh::paths_from(g, std::int64_t{62});
  CHECK(from_corner.reachable(8));  // column 8 is even
  CHECK_FALSE(from_corner.reachable(0));
  const auto comps = gofresh::strongly_connected_components(g);
  static_assert(std::same_as<decltype(comps.label)::value_type, std::int64_t>);
  CHECK(comps.count > 1);
  CHECK(gofresh::strongly_connected_components(frozen).label == comps.label);
}

TEST_CASE("Weighted paths equal Bellman-Ford and refuse bad weights", "[graph][paths]") {
  gofresh::Rng rng(5);
  const CSRGraph g(gofresh::test::random_graph(rng, 40, 160));
  std::vector<double> w(static_cast<std::size_t>(g.num_edges()));
  for (auto& x : w) x = gofresh::uniform(rng, 0.1, 3.0);
  auto weight = [&](Vertex u, Vertex v) { return w[static_cast<std::size_t>(g.edge_index(u, v))]; };
  for (Vertex r = 0; r < 40; r += 9) {
    // Bellman-Ford from r.
    std::vector<double> d(40, std::numeric_limits<double>::infinity());
    d[static_cast<std::size_t>(r)] = 0;
    for (int pass = 0; pass < 40; ++pass)
      for (Vertex u = 0; u < 40; ++u)
        for (const Vertex v : g.out_edges(u))
          d[static_cast<std::size_t>(v)] = std::min(d[static_cast<std::size_t>(v)],
                                                    d[static_cast<std::size_t>(u)] + weight(u, v));
    const auto from = gofresh::weighted_paths_from(g, r, weight);
    const auto to = gofresh::weighted_paths_to(ListStorage(g), r, weight);
    for (Vertex v = 0; v < 40; ++v) {
      CHECK(from.distance[static_cast<std::size_t>(v)] == Approx(d[static_cast<std::size_t>(v)]));
      const auto p = from.path(v);
      double length = 0;
      for (std::size_t k = 0; k + 1 < p.size(); ++k) length += weight(p[k], p[k + 1]);
      if (!p.empty()) CHECK(length == Approx(d[static_cast<std::size_t>(v)]));
      CHECK(to.reachable(v) == gofresh::paths_to(g, r).reachable(v));
    }
  }
  const CSRGraph line(3, {{0, 1}, {1, 2}});
  CHECK_THROWS_WITH(
      gofresh::weighted_paths_from(line, 0, [](Vertex u, Vertex) { return u == 1 ? -1.0 : 1.0; }),
      Catch::Matchers::Contains("edge 1 -> 2 is -1"));
  CHECK_THROWS_WITH(gofresh::paths_from(line, 3), Catch::Matchers::Contains("vertex 3 outside"));
}

TEST_CASE("On-demand paths: the table's answers from a bounded cache, on any thread count",
          "[graph][paths]") {
  gofresh::Rng rng(8);
  const CSRGraph g(gofresh::test::random_graph(rng, 80, 300));
  const gofresh::ShortestPaths<> table(g);
  const auto lazy = gofresh::ShortestPaths<>::on_demand(g, 3);
  CHECK(lazy.storage() == gofresh::PathStorage::kOnDemand);
  CHECK(table.storage() == gofresh::PathStorage::kAllPairs);
  require_same_paths(lazy, table);
  // Target by target, each column was computed once.
  CHECK(lazy.columns_computed() == 80);
  for (Vertex a = 0; a < 80; a += 11)
    for (Vertex b = 0; b < 80; b += 5) CHECK(lazy.path(a, b) == table.path(a, b));
  // The cache holds three: of the 16 targets each a asks for, none is still there.
  CHECK(lazy.columns_computed() == 80 + 8 * 16);
  CHECK(lazy.memory_bytes() < table.memory_bytes());
  CHECK_THROWS_AS((void)lazy.hop_table(), std::logic_error);
  // Queries from many threads at once, targets shuffled: the same answers.
  std::vector<std::uint16_t> hops(80 * 80);
  const auto many = gofresh::ShortestPaths<>::on_demand(g, 2);
  gofresh::parallel_for(80 * 80, [&](gofresh::Index k) {
    const auto s = static_cast<Vertex>(k % 80), t = static_cast<Vertex>((k * 37) % 80);
    hops[static_cast<std::size_t>(k)] = many.hops(s, t);
  });
  for (gofresh::Index k = 0; k < 80 * 80; ++k)
    REQUIRE(hops[static_cast<std::size_t>(k)] ==
            table.hops(static_cast<Vertex>(k % 80), static_cast<Vertex>((k * 37) % 80)));
  // A copy answers the same from a cache of its own.
  const auto copy = many;
  CHECK(copy.cached_targets() == 2);
  CHECK(copy.columns_computed() == 0);
  CHECK(copy.hops(1, 2) == table.hops(1, 2));
  // A path longer than the hop type holds is an error, not a wrong answer.
  std::vector<std::pair<Vertex, Vertex>> chain;
  for (Vertex v = 0; v + 1 < 300; ++v) chain.emplace_back(v, v + 1);
  const auto narrow = gofresh::ShortestPaths<std::uint8_t>::on_demand(CSRGraph(300, chain));
  CHECK(narrow.hops(0, 100) == 100);
  CHECK_THROWS_WITH(narrow.hops(0, 299), Catch::Matchers::Contains("does not fit this hop type"));
  CHECK_THROWS_WITH(gofresh::ShortestPaths<>::on_demand(g, 0),
                    Catch::Matchers::Contains("cached_targets must be >= 1"));
}

TEST_CASE("A 100,000-node memory: paths on demand in bounded memory", "[graph][paths][large]") {
  const Vertex w = 400, h = 250;  // 100,000 nodes
  const CSRGraph g = grid(w, h);
  REQUIRE(g.num_vertices() == 100'000);
  CHECK_THROWS_WITH(gofresh::ShortestPaths<>(g), Catch::Matchers::Contains("kOnDemand"));
  const auto paths = gofresh::ShortestPaths<>::on_demand(g, 8);
  // Corner to corner, and back against the one-way rows: the grid distance either way, as
  // moving left is allowed in rows 1 and 2 of every 3.
  const Vertex last = w * h - 1;
  CHECK(paths.hops(0, last) == (w - 1) + (h - 1));
  CHECK(paths.hops(last, 0) == (w - 1) + (h - 1));
  const auto p = paths.path(last, 0);
  REQUIRE(p.size() == static_cast<std::size_t>(w - 1 + h - 1 + 1));
  for (std::size_t k = 0; k + 1 < p.size(); ++k) REQUIRE(g.has_edge(p[k], p[k + 1]));
  for (Vertex t = 0; t < 100; ++t) (void)paths.hops(0, t * 997);
  CHECK(paths.columns_computed() == 2 + 99);  // target 0 was still cached
  // The reversed topology and eight columns; the table would take 60 GB.
  CHECK(paths.memory_bytes() < 12'000'000);
  // A memory of that size goes through its file without a table.
  gofresh::ReachabilityGraph memory;
  std::vector<gofresh::MemoryNode> nodes(100'000);
  for (std::size_t v = 0; v < nodes.size(); ++v) {
    nodes[v].state = static_cast<gofresh::Index>(v);
    nodes[v].observation = gofresh::Vector<float>::Constant(2, static_cast<float>(v));
    nodes[v].embedding = gofresh::Vector<float>::Zero(1);
  }
  memory.graph = gofresh::Graph<gofresh::MemoryNode, CSRGraph>(std::move(nodes), g);
  memory.provenance.offsets.assign(static_cast<std::size_t>(g.num_edges()) + 1, 0);
  memory.provenance.first_edge.assign(g.offsets().begin(), g.offsets().end());
  memory.nn_out = {0, last};
  memory.nn_in = {0, last};
  memory.paths = gofresh::ShortestPaths<>::on_demand(g, 4);
  CHECK(memory.graph_distance(0, 1) == (w - 1) + (h - 1));
  const gofresh::test::TempDir dir;
  gofresh::save_graph(dir / "large.bin", memory);
  const auto back = gofresh::load_graph(dir / "large.bin");
  CHECK(back.paths.storage() == gofresh::PathStorage::kOnDemand);
  CHECK(back.paths.cached_targets() == 4);
  CHECK(back.graph_distance(1, 0) == (w - 1) + (h - 1));
}

TEST_CASE("build_graph: on-demand paths answer as the table does; any storage keeps provenance",
          "[graph][paths][builder]") {
  const gofresh::test::DriftModel model{.radius = 1.0f, .drift = 0.3f};
  const auto data = gofresh::test::random_walks(20, 30, 4);
  const auto table = gofresh::build_graph(model, data, {.capacity = 1000});
  gofresh::GraphBuilderConfig lazy_config{.capacity = 1000};
  lazy_config.paths = gofresh::PathStorage::kOnDemand;
  lazy_config.cached_targets = 5;
  const auto lazy = gofresh::build_graph(model, data, lazy_config);
  REQUIRE(lazy.num_nodes() == table.num_nodes());
  require_same_paths(lazy.paths, table.paths);
  const auto listed = gofresh::build_graph<ListStorage>(model, data, {.capacity = 1000});
  require_same_paths(listed.paths, table.paths);
  for (Vertex u = 0; u < table.num_nodes(); ++u)
    for (const Vertex v : table.out_edges(u)) {
      const auto a = listed.transitions_behind(u, v), b = table.transitions_behind(u, v);
      REQUIRE(std::vector<std::int64_t>(a.begin(), a.end()) ==
              std::vector<std::int64_t>(b.begin(), b.end()));
    }
  // The file: on-demand paths without a table, and a storage of another order on load.
  const gofresh::test::TempDir dir;
  gofresh::save_graph(dir / "table.bin", table);
  gofresh::save_graph(dir / "lazy.bin", lazy);
  CHECK(std::filesystem::file_size(dir / "lazy.bin") <
        std::filesystem::file_size(dir / "table.bin"));
  const auto lazy_back = gofresh::load_graph(dir / "lazy.bin");
  REQUIRE(lazy_back.built_with);
  CHECK(lazy_back.built_with->paths == gofresh::PathStorage::kOnDemand);
  CHECK(lazy_back.built_with->cached_targets == 5);
  require_same_paths(lazy_back.paths, table.paths);
  const auto as_list = gofresh::load_graph<ListStorage>(dir / "table.bin");
  for (Vertex u = 0; u < table.num_nodes(); ++u)
    for (const Vertex v : table.out_edges(u)) {
      const auto a = as_list.transitions_behind(u, v), b = table.transitions_behind(u, v);
      REQUIRE(std::vector<std::int64_t>(a.begin(), a.end()) ==
              std::vector<std::int64_t>(b.begin(), b.end()));
    }
  CHECK_THROWS_WITH(gofresh::build_graph(model, data, {.capacity = 100'000}),
                    Catch::Matchers::Contains("paths = on_demand holds more"));
}
