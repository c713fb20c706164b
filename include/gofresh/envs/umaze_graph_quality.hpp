/// @file
/// How well a graph memory built on U-maze data follows the maze: edges through walls, and
/// hops from the start room to each room.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "gofresh/core/types.hpp"
#include "gofresh/envs/point_umaze.hpp"
#include "gofresh/graph/quality.hpp"
#include "gofresh/graph/reachability_graph.hpp"

namespace gofresh::envs {

/// Graph quality on the U-maze (see umaze_graph_quality).
struct UMazeGraphQuality {
  /// Hops against the room-aware oracle distance; far edges span more than
  /// kUMazeFarEdgeDistance.
  GraphQuality oracle;
  /// Edges between rooms that are not adjacent along the U (1-3, 2-4 and 1-4, which a wall
  /// separates): none in a graph that follows the maze.
  std::int64_t non_adjacent_room_edges = 0;
  std::array<Index, 4> nodes_per_room{};  ///< rooms 1..4 at index 0..3
  /// Median hops from the nodes of room 1 (the start room) to the nodes of each room (index
  /// 0..3; -1 for a room without nodes). Along the U they increase: 1 < 2 < 3 < 4.
  std::array<double, 4> median_hops_from_start_room{};
};

/// The oracle distance one transition's edge can span: NN_in(s_t) and NN_out(s_t+1) are each
/// within tau_reach = 5 steps of the transition, a step moves at most 1 unit, so an edge joins
/// nodes at most 5 + 1 + 5 units apart.
inline constexpr double kUMazeFarEdgeDistance = 11.0;

namespace detail {

inline double median_of(std::vector<double>& v) {
  if (v.empty()) return -1;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

}  // namespace detail

/// Measures a graph memory of U-maze states: graph_quality against UMaze::oracle_distance on the
/// nodes' (x, y), the edges between non-adjacent rooms, and the median hops from the start room
/// to each room. Node observations must start with x, y (PointUMaze's observation).
/// @throws std::invalid_argument if the node observations have fewer than 2 entries.
template <MemoryGraphStorage Storage>
[[nodiscard]] UMazeGraphQuality umaze_graph_quality(const BasicReachabilityGraph<Storage>& g,
                                                    const GraphQualityConfig& base = {}) {
  const Matrix<float> obs = g.node_observations();
  const Vertex n = g.num_nodes();
  GOFRESH_EXPECTS(n == 0 || obs.rows() >= 2, cat("umaze_graph_quality: node observations have ",
                                                 obs.rows(), " entries, expected x and y first"));
  const Matrix<double> xy = obs.topRows(std::min<Index>(2, obs.rows())).template cast<double>();
  GraphQualityConfig config = base;
  config.far_distance = kUMazeFarEdgeDistance;
  UMazeGraphQuality q;
  q.oracle = graph_quality(
      g.paths, xy,
      [](const auto& a, const auto& b) {
        return UMaze::oracle_distance({a(0), a(1)}, {b(0), b(1)});
      },
      config);
  std::vector<int> room(static_cast<std::size_t>(n));
  for (Vertex v = 0; v < n; ++v) {
    room[static_cast<std::size_t>(v)] = UMaze::room_of(xy(0, v), xy(1, v));
    ++q.nodes_per_room[static_cast<std::size_t>(room[static_cast<std::size_t>(v)] - 1)];
  }
  for (Vertex u = 0; u < n; ++u)
    for (const Vertex v : g.out_edges(u))
      if (std::abs(room[static_cast<std::size_t>(u)] - room[static_cast<std::size_t>(v)]) >= 2)
        ++q.non_adjacent_room_edges;
  std::array<std::vector<double>, 4> hops;
  for (Vertex a = 0; a < n; ++a) {
    if (room[static_cast<std::size_t>(a)] != 1) continue;
    for (Vertex b = 0; b < n; ++b)
      if (g.paths.reachable(a, b))
        hops[static_cast<std::size_t>(room[static_cast<std::size_t>(b)] - 1)].push_back(
            static_cast<double>(g.paths.hops(a, b)));
  }
  for (std::size_t r = 0; r < 4; ++r) q.median_hops_from_start_room[r] = detail::median_of(hops[r]);
  return q;
}

}  // namespace gofresh::envs
