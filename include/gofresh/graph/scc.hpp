/// @file
/// Strongly connected components (iterative Tarjan; no recursion, any graph size).
#pragma once

#include <algorithm>
#include <concepts>
#include <ranges>
#include <vector>

#include "gofresh/graph/concepts.hpp"
#include "gofresh/graph/csr.hpp"

namespace gofresh {

/// Component labels of a directed graph with vertex ids of type `Id`.
template <std::integral Id>
struct BasicComponents {
  std::vector<Id> label;  ///< component of each vertex, 0..count-1
  Id count = 0;

  /// Vertices of each component, in increasing order.
  [[nodiscard]] std::vector<std::vector<Id>> members() const {
    std::vector<std::vector<Id>> out(static_cast<std::size_t>(count));
    for (std::size_t v = 0; v < label.size(); ++v)
      out[static_cast<std::size_t>(label[v])].push_back(static_cast<Id>(v));
    return out;
  }
};

/// Component labels of a graph with the memory's ids.
using Components = BasicComponents<Vertex>;

namespace detail {

// Tarjan over random-access heads (a CSR): positions into out_edges stay valid across frames.
template <std::integral Id, class G>
[[nodiscard]] BasicComponents<Id> tarjan(const G& g) {
  const auto n = static_cast<std::size_t>(g.num_vertices());
  constexpr Id kUnseen = -1;
  std::vector<Id> index(n, kUnseen), low(n, 0), raw(n, kUnseen);
  std::vector<char> on_stack(n, 0);
  std::vector<Id> stack;
  struct Frame {
    Id v;
    std::size_t next;  // position in out_edges(v)
  };
  std::vector<Frame> call;
  Id counter = 0;
  Id components = 0;
  for (std::size_t root = 0; root < n; ++root) {
    if (index[root] != kUnseen) continue;
    call.push_back({static_cast<Id>(root), 0});
    index[root] = low[root] = counter++;
    stack.push_back(static_cast<Id>(root));
    on_stack[root] = 1;
    while (!call.empty()) {
      Frame& f = call.back();
      const auto v = static_cast<std::size_t>(f.v);
      const auto out = g.out_edges(f.v);
      if (f.next < out.size()) {
        const auto w = static_cast<std::size_t>(out[f.next++]);
        if (index[w] == kUnseen) {
          index[w] = low[w] = counter++;
          stack.push_back(static_cast<Id>(w));
          on_stack[w] = 1;
          call.push_back({static_cast<Id>(w), 0});
        } else if (on_stack[w]) {
          low[v] = std::min(low[v], index[w]);
        }
        continue;
      }
      if (low[v] == index[v]) {
        Id w;
        do {
          w = stack.back();
          stack.pop_back();
          on_stack[static_cast<std::size_t>(w)] = 0;
          raw[static_cast<std::size_t>(w)] = components;
        } while (static_cast<std::size_t>(w) != v);
        ++components;
      }
      call.pop_back();
      if (!call.empty()) {
        const auto parent = static_cast<std::size_t>(call.back().v);
        low[parent] = std::min(low[parent], low[v]);
      }
    }
  }
  // Renumber by smallest member.
  std::vector<Id> remap(static_cast<std::size_t>(components), kUnseen);
  BasicComponents<Id> result;
  result.label.resize(n);
  for (std::size_t v = 0; v < n; ++v) {
    auto& r = remap[static_cast<std::size_t>(raw[v])];
    if (r == kUnseen) r = result.count++;
    result.label[v] = r;
  }
  return result;
}

}  // namespace detail

/// Strongly connected components by Tarjan's algorithm with an explicit stack: O(V + E).
/// Labels are numbered in order of each component's smallest vertex, so they depend neither on
/// traversal details nor on the order the storage lists heads in. A storage whose out_edges are
/// not random-access views into the storage (a set, a list, a computed view, a container
/// returned by value) is first frozen into a CSR (O(V + E)).
template <GraphStorage G>
[[nodiscard]] BasicComponents<vertex_id_t<G>> strongly_connected_components(const G& g) {
  using Id = vertex_id_t<G>;
  using Heads = decltype(g.out_edges(Id{}));
  if constexpr (std::ranges::random_access_range<Heads> && std::ranges::sized_range<Heads> &&
                std::ranges::borrowed_range<Heads>)
    return detail::tarjan<Id>(g);
  else
    return detail::tarjan<Id>(BasicCSRGraph<Id>(g));
}

/// Marks the vertices reachable from `source` (itself included) by breadth-first search.
template <GraphStorage G>
[[nodiscard]] std::vector<char> reachable_from(const G& g, vertex_id_t<G> source) {
  using Id = vertex_id_t<G>;
  std::vector<char> seen(static_cast<std::size_t>(g.num_vertices()), 0);
  std::vector<Id> queue{source};
  seen[static_cast<std::size_t>(source)] = 1;
  for (std::size_t q = 0; q < queue.size(); ++q)
    for (const auto head : g.out_edges(queue[q])) {
      const auto w = static_cast<Id>(head);
      if (!seen[static_cast<std::size_t>(w)]) {
        seen[static_cast<std::size_t>(w)] = 1;
        queue.push_back(w);
      }
    }
  return seen;
}

}  // namespace gofresh
