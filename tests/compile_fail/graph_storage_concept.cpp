// Graph rejects a storage whose out_edges() is not const (traversals run from several threads
// on a const graph); the positive control has it const.
#include <gofresh/graph/graph.hpp>

#include <vector>

struct CandidateStorage {
  std::vector<gofresh::Vertex> none;
  [[nodiscard]] gofresh::Vertex num_vertices() const { return 1; }
  [[nodiscard]] std::int64_t num_edges() const { return 0; }
#if defined(GOFRESH_COMPILE_FAIL)
  std::span<const gofresh::Vertex> out_edges(gofresh::Vertex) { return none; }
#else
  [[nodiscard]] std::span<const gofresh::Vertex> out_edges(gofresh::Vertex) const { return none; }
#endif
  [[nodiscard]] bool has_edge(gofresh::Vertex, gofresh::Vertex) const { return false; }
};

using Memory = gofresh::Graph<int, CandidateStorage>;
static_assert(sizeof(Memory) > 0);
