/// @file
/// The GraphStorage concepts: the topology a Graph is built on.
#pragma once

#include <concepts>
#include <cstdint>
#include <span>

namespace gofresh {

/// Dense vertex id, 0..num_vertices()-1.
using Vertex = std::int32_t;

/// Read access to a directed graph's topology.
///
/// Semantic requirements: vertices are the dense ids 0..num_vertices()-1; `out_edges(u)` lists
/// the distinct heads v of the edges u -> v in increasing order (so every traversal is
/// deterministic); `num_edges()` is the total number of such edges; `has_edge(u, v)` agrees with
/// `out_edges`. All of these are const and may be called from several threads at once.
template <class G>
concept GraphStorage = requires(const G& g, Vertex u) {
  { g.num_vertices() } -> std::convertible_to<Vertex>;
  { g.num_edges() } -> std::convertible_to<std::int64_t>;
  { g.out_edges(u) } -> std::convertible_to<std::span<const Vertex>>;
  { g.has_edge(u, u) } -> std::convertible_to<bool>;
};

/// Checks `G` against GraphStorage one requirement at a time, each failure a static_assert
/// that names what is missing; true when all hold.
template <class G>
constexpr bool check_graph_storage() {
  static_assert(
      requires(const G& g) {
        { g.num_vertices() } -> std::convertible_to<Vertex>;
      },
      "GraphStorage: num_vertices() must be a const member function returning a Vertex count");
  static_assert(
      requires(const G& g) {
        { g.num_edges() } -> std::convertible_to<std::int64_t>;
      },
      "GraphStorage: num_edges() must be a const member function returning an edge count");
  static_assert(
      requires(const G& g, Vertex u) {
        { g.out_edges(u) } -> std::convertible_to<std::span<const Vertex>>;
      },
      "GraphStorage: out_edges(u) must be a const member function returning the sorted heads "
      "as std::span<const Vertex>");
  static_assert(
      requires(const G& g, Vertex u) {
        { g.has_edge(u, u) } -> std::convertible_to<bool>;
      },
      "GraphStorage: has_edge(u, v) must be a const member function returning bool");
  return GraphStorage<G>;
}

/// A GraphStorage that can grow.
///
/// Semantic requirements: `add_vertex()` returns the next dense id; `add_edge(u, v)` inserts
/// u -> v and returns true, or returns false and changes nothing if the edge exists
/// (idempotent); self-loops are allowed by the storage (builders choose to drop them).
template <class G>
concept MutableGraphStorage = GraphStorage<G> && requires(G& g, Vertex u) {
  { g.add_vertex() } -> std::convertible_to<Vertex>;
  { g.add_edge(u, u) } -> std::convertible_to<bool>;
};

}  // namespace gofresh
