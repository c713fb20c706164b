/// @file
/// The GraphStorage concepts: the topology a Graph is built on.
#pragma once

#include <algorithm>
#include <concepts>
#include <cstdint>
#include <ranges>
#include <type_traits>
#include <vector>

namespace gofresh {

/// Dense vertex id, 0..num_vertices()-1: the built-in storages' and the memory's id type.
using Vertex = std::int32_t;

namespace detail {
template <class G>
struct vertex_id {
  using type = Vertex;
};
template <class G>
requires requires { typename G::vertex_type; }
struct vertex_id<G> {
  using type = typename G::vertex_type;
};
}  // namespace detail

/// A storage's vertex id type: its `vertex_type` member where it declares one (any integral
/// type, e.g. std::int64_t for graphs of more than 2^31 vertices), Vertex otherwise.
template <class G>
using vertex_id_t = typename detail::vertex_id<G>::type;

/// Read access to a directed graph's topology.
///
/// `out_edges(u)` may return any forward range of ids: a span into contiguous storage, a
/// std::set, a std::list, a view computed on the fly (an implicit graph), or a container by
/// value. Semantic requirements: vertices are the dense ids 0..num_vertices()-1 of type
/// vertex_id_t<G>; `out_edges(u)` lists the distinct heads v of the edges u -> v, in an order
/// that is the same at every call (not necessarily increasing: the library's results do not
/// depend on it, as its algorithms search a sorted CSR copy or break ties by the smallest id);
/// `num_edges()` is the total number of such edges; `has_edge(u, v)` agrees with `out_edges`. All
/// of these are const and may be called from several threads at once.
template <class G>
concept GraphStorage = std::integral<vertex_id_t<G>> && requires(const G& g, vertex_id_t<G> u) {
  { g.num_vertices() } -> std::convertible_to<vertex_id_t<G>>;
  { g.num_edges() } -> std::convertible_to<std::int64_t>;
  { g.out_edges(u) } -> std::ranges::forward_range;
  requires std::convertible_to<std::ranges::range_value_t<decltype(g.out_edges(u))>,
                               vertex_id_t<G>>;
  { g.has_edge(u, u) } -> std::convertible_to<bool>;
};

/// Checks `G` against GraphStorage one requirement at a time, each failure a static_assert
/// that names what is missing; true when all hold.
template <class G>
constexpr bool check_graph_storage() {
  using Id = vertex_id_t<G>;
  static_assert(std::integral<Id>, "GraphStorage: vertex_type must be an integral type");
  static_assert(
      requires(const G& g) {
        { g.num_vertices() } -> std::convertible_to<Id>;
      },
      "GraphStorage: num_vertices() must be a const member function returning a vertex count");
  static_assert(
      requires(const G& g) {
        { g.num_edges() } -> std::convertible_to<std::int64_t>;
      },
      "GraphStorage: num_edges() must be a const member function returning an edge count");
  static_assert(
      requires(const G& g, Id u) {
        { g.out_edges(u) } -> std::ranges::forward_range;
      },
      "GraphStorage: out_edges(u) must be a const member function returning a forward range "
      "of the heads (a span, a set, a list, a view...)");
  if constexpr (requires(const G& g, Id u) {
                  { g.out_edges(u) } -> std::ranges::forward_range;
                })
    static_assert(
        std::convertible_to<
            std::ranges::range_value_t<decltype(std::declval<const G&>().out_edges(Id{}))>, Id>,
        "GraphStorage: the elements of out_edges(u) must convert to the vertex id type");
  static_assert(
      requires(const G& g, Id u) {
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
concept MutableGraphStorage = GraphStorage<G> && requires(G& g, vertex_id_t<G> u) {
  { g.add_vertex() } -> std::convertible_to<vertex_id_t<G>>;
  { g.add_edge(u, u) } -> std::convertible_to<bool>;
};

/// A GraphStorage with the memory's 32-bit ids, which the graph memory (BasicReachabilityGraph)
/// and everything on it use; generic algorithms (CSR, components, paths) take any id type.
template <class G>
concept MemoryGraphStorage = GraphStorage<G> && std::same_as<vertex_id_t<G>, Vertex>;

/// The heads of u's edges in increasing order, whatever order the storage lists them in.
template <GraphStorage G>
[[nodiscard]] auto sorted_out_edges(const G& g, vertex_id_t<G> u) {
  std::vector<vertex_id_t<G>> heads;
  for (const auto v : g.out_edges(u)) heads.push_back(static_cast<vertex_id_t<G>>(v));
  std::ranges::sort(heads);
  return heads;
}

}  // namespace gofresh
