// A user graph storage for tests: a dense adjacency matrix, with the sorted heads that
// out_edges must return. Frozen: built from any other storage, as the memory's storage is.
#pragma once

#include <gofresh/graph/concepts.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace gofresh::test {

class MatrixStorage {
 public:
  MatrixStorage() = default;
  template <GraphStorage G>
  explicit MatrixStorage(const G& g)
      : n_(g.num_vertices()),
        adjacent_(static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_), 0),
        heads_(static_cast<std::size_t>(n_)) {
    for (Vertex u = 0; u < n_; ++u)
      for (const Vertex v : g.out_edges(u)) adjacent_[index(u, v)] = 1;
    for (Vertex u = 0; u < n_; ++u)
      for (Vertex v = 0; v < n_; ++v)
        if (adjacent_[index(u, v)]) {
          heads_[static_cast<std::size_t>(u)].push_back(v);
          ++edges_;
        }
  }

  [[nodiscard]] Vertex num_vertices() const { return n_; }
  [[nodiscard]] std::int64_t num_edges() const { return edges_; }
  [[nodiscard]] std::span<const Vertex> out_edges(Vertex u) const {
    return heads_[static_cast<std::size_t>(u)];
  }
  [[nodiscard]] bool has_edge(Vertex u, Vertex v) const { return adjacent_[index(u, v)] != 0; }

 private:
  [[nodiscard]] std::size_t index(Vertex u, Vertex v) const {
    return static_cast<std::size_t>(u) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(v);
  }
  Vertex n_ = 0;
  std::vector<char> adjacent_;
  std::vector<std::vector<Vertex>> heads_;
  std::int64_t edges_ = 0;
};
static_assert(GraphStorage<MatrixStorage>);
static_assert(!MutableGraphStorage<MatrixStorage>);

}  // namespace gofresh::test
