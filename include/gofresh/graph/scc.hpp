/// @file
/// Strongly connected components (iterative Tarjan; no recursion, any graph size).
#pragma once

#include <algorithm>
#include <vector>

#include "gofresh/graph/concepts.hpp"

namespace gofresh {

/// Component labels of a directed graph.
struct Components {
  std::vector<Vertex> label;  ///< component of each vertex, 0..count-1
  Vertex count = 0;

  /// Vertices of each component, in increasing order.
  [[nodiscard]] std::vector<std::vector<Vertex>> members() const {
    std::vector<std::vector<Vertex>> out(static_cast<std::size_t>(count));
    for (std::size_t v = 0; v < label.size(); ++v)
      out[static_cast<std::size_t>(label[v])].push_back(static_cast<Vertex>(v));
    return out;
  }
};

/// Strongly connected components by Tarjan's algorithm with an explicit stack: O(V + E).
/// Labels are numbered in order of each component's smallest vertex, so they do not depend on
/// traversal details.
template <GraphStorage G>
[[nodiscard]] Components strongly_connected_components(const G& g) {
  const auto n = static_cast<std::size_t>(g.num_vertices());
  constexpr Vertex kUnseen = -1;
  std::vector<Vertex> index(n, kUnseen), low(n, 0), raw(n, kUnseen);
  std::vector<char> on_stack(n, 0);
  std::vector<Vertex> stack;
  struct Frame {
    Vertex v;
    std::size_t next;  // position in out_edges(v)
  };
  std::vector<Frame> call;
  Vertex counter = 0;
  Vertex components = 0;
  for (std::size_t root = 0; root < n; ++root) {
    if (index[root] != kUnseen) continue;
    call.push_back({static_cast<Vertex>(root), 0});
    index[root] = low[root] = counter++;
    stack.push_back(static_cast<Vertex>(root));
    on_stack[root] = 1;
    while (!call.empty()) {
      Frame& f = call.back();
      const auto v = static_cast<std::size_t>(f.v);
      const auto out = g.out_edges(f.v);
      if (f.next < out.size()) {
        const auto w = static_cast<std::size_t>(out[f.next++]);
        if (index[w] == kUnseen) {
          index[w] = low[w] = counter++;
          stack.push_back(static_cast<Vertex>(w));
          on_stack[w] = 1;
          call.push_back({static_cast<Vertex>(w), 0});
        } else if (on_stack[w]) {
          low[v] = std::min(low[v], index[w]);
        }
        continue;
      }
      if (low[v] == index[v]) {
        Vertex w;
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
  std::vector<Vertex> remap(static_cast<std::size_t>(components), kUnseen);
  Components result;
  result.label.resize(n);
  for (std::size_t v = 0; v < n; ++v) {
    auto& r = remap[static_cast<std::size_t>(raw[v])];
    if (r == kUnseen) r = result.count++;
    result.label[v] = r;
  }
  return result;
}

/// Marks the vertices reachable from `source` (itself included) by breadth-first search.
template <GraphStorage G>
[[nodiscard]] std::vector<char> reachable_from(const G& g, Vertex source) {
  std::vector<char> seen(static_cast<std::size_t>(g.num_vertices()), 0);
  std::vector<Vertex> queue{source};
  seen[static_cast<std::size_t>(source)] = 1;
  for (std::size_t q = 0; q < queue.size(); ++q)
    for (const Vertex w : g.out_edges(queue[q]))
      if (!seen[static_cast<std::size_t>(w)]) {
        seen[static_cast<std::size_t>(w)] = 1;
        queue.push_back(w);
      }
  return seen;
}

}  // namespace gofresh
