// SVG pictures of the U-maze: the graph memory over the walls, and reward heatmaps toward a
// goal (the paper's Figure 3 b, c).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <gofresh/core/archive.hpp>
#include <gofresh/envs/point_umaze.hpp>
#include <gofresh/graph/reachability_graph.hpp>

namespace gofresh::examples {

namespace detail {

constexpr double kPixels = 12.0;  // per maze unit
constexpr double kX0 = -6.0, kY0 = -30.0, kSpan = 36.0;

inline double px(double x) { return (x - kX0) * kPixels; }
// SVG y grows downward; the maze's y grows "down the grid" as it becomes less negative, so
// rows are drawn in grid order with row 0 at the top.
inline double py(double y) { return (y - kY0) * kPixels; }

inline std::string header(const std::string& title) {
  const double size = kSpan * kPixels;
  return cat("<svg xmlns='http://www.w3.org/2000/svg' width='", size, "' height='", size + 24,
             "' viewBox='0 0 ", size, " ", size + 24,
             "'>\n<rect width='100%' height='100%' fill='white'/>\n", "<text x='6' y='", size + 17,
             "' font-family='sans-serif' font-size='14'>", title, "</text>\n");
}

inline std::string walls() {
  std::string s;
  for (int i = 0; i < envs::UMaze::kRows; ++i)
    for (int j = 0; j < envs::UMaze::kCols; ++j) {
      if (!envs::UMaze::is_wall_cell(i, j)) continue;
      const auto c = envs::UMaze::cell_centre(i, j);
      s += cat("<rect x='", px(c.x - 2), "' y='", py(c.y - 2), "' width='", 4 * kPixels,
               "' height='", 4 * kPixels, "' fill='#555'/>\n");
    }
  return s;
}

// A perceptually ordered ramp (dark blue -> teal -> yellow), t in [0, 1].
inline std::string colour(double t) {
  static constexpr std::array<std::array<double, 3>, 5> kStops = {
      {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}}};
  t = std::clamp(t, 0.0, 1.0) * 4.0;
  const auto k = std::min<std::size_t>(3, static_cast<std::size_t>(t));
  const double f = t - static_cast<double>(k);
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x",
                static_cast<int>(kStops[k][0] + f * (kStops[k + 1][0] - kStops[k][0])),
                static_cast<int>(kStops[k][1] + f * (kStops[k + 1][1] - kStops[k][1])),
                static_cast<int>(kStops[k][2] + f * (kStops[k + 1][2] - kStops[k][2])));
  return buf;
}

// A value to 3 significant digits, as the logs print them.
inline std::string significant(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace detail

/// One episode to draw: the positions driven and, when planned, the waypoints headed for.
struct EpisodeTrace {
  std::string label;
  std::string colour;
  std::vector<envs::Point2> path;       ///< positions, one per step
  std::vector<envs::Point2> waypoints;  ///< distinct waypoints in the order they were used
};

/// The maze walls, the goal, and episodes driven toward it (paths as lines, waypoints as
/// numbered dots), with a legend.
inline void draw_episodes_svg(const std::filesystem::path& path, const std::string& title,
                              envs::Point2 goal, const std::vector<EpisodeTrace>& episodes) {
  using namespace detail;
  std::string s = header(title);
  s += walls();
  for (std::size_t k = 0; k < episodes.size(); ++k) {
    const auto& e = episodes[k];
    std::string points;
    for (const auto& p : e.path) points += cat(px(p.x), ",", py(p.y), " ");
    s += cat("<polyline points='", points, "' fill='none' stroke='", e.colour,
             "' stroke-width='2'/>\n");
    for (std::size_t w = 0; w < e.waypoints.size(); ++w) {
      const auto& p = e.waypoints[w];
      s += cat("<circle cx='", px(p.x), "' cy='", py(p.y), "' r='4' fill='", e.colour,
               "' fill-opacity='0.5'/><text x='", px(p.x) + 5, "' y='", py(p.y) - 4,
               "' font-family='sans-serif' font-size='9'>", w + 1, "</text>\n");
    }
    if (!e.path.empty())
      s += cat("<circle cx='", px(e.path.front().x), "' cy='", py(e.path.front().y),
               "' r='4' fill='black'/>\n");
    s += cat("<rect x='", 10, "' y='", 10 + 18 * static_cast<double>(k),
             "' width='12' height='12' fill='", e.colour, "'/><text x='28' y='",
             21 + 18 * static_cast<double>(k), "' font-family='sans-serif' font-size='12'>",
             e.label, "</text>\n");
  }
  s += cat("<circle cx='", px(goal.x), "' cy='", py(goal.y),
           "' r='6' fill='none' stroke='red' stroke-width='3'/>\n");
  write_file_atomic(path, s + "</svg>\n");
}

/// The maze walls with the graph's nodes (coloured by room) and edges.
inline void draw_graph_svg(const std::filesystem::path& path, const ReachabilityGraph& g) {
  using namespace detail;
  static constexpr std::array<const char*, 5> kRoom = {"#000", "#1f77b4", "#2ca02c", "#ff7f0e",
                                                       "#d62728"};
  std::string s = header(cat("graph memory: ", g.num_nodes(), " nodes, ", g.num_edges(), " edges"));
  s += walls();
  for (Vertex u = 0; u < g.num_nodes(); ++u)
    for (const Vertex v : g.out_edges(u)) {
      const auto& a = g.node(u).observation;
      const auto& b = g.node(v).observation;
      s += cat("<line x1='", px(a(0)), "' y1='", py(a(1)), "' x2='", px(b(0)), "' y2='", py(b(1)),
               "' stroke='#999' stroke-width='0.6' stroke-opacity='0.6'/>\n");
    }
  for (Vertex u = 0; u < g.num_nodes(); ++u) {
    const auto& o = g.node(u).observation;
    const int room = envs::UMaze::room_of(o(0), o(1));
    s += cat("<circle cx='", px(o(0)), "' cy='", py(o(1)), "' r='2.5' fill='",
             kRoom[static_cast<std::size_t>(room)], "'/>\n");
  }
  write_file_atomic(path, s + "</svg>\n");
}

/// A heatmap of `value(x, y)` over the free space (0.5-unit cells), low values dark, with the
/// goal marked.
inline void draw_heatmap_svg(const std::filesystem::path& path, const std::string& title,
                             envs::Point2 goal,
                             const std::function<double(double, double)>& value) {
  using namespace detail;
  constexpr double kCell = 0.5;
  std::vector<std::array<double, 3>> cells;
  double lo = INFINITY, hi = -INFINITY;
  for (double y = -26 + kCell / 2; y < 2; y += kCell)
    for (double x = -2 + kCell / 2; x < 26; x += kCell) {
      if (!envs::UMaze::is_valid(x, y)) continue;
      const double v = value(x, y);
      cells.push_back({x, y, v});
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  std::string s =
      header(cat(title, " (", detail::significant(lo), " .. ", detail::significant(hi), ")"));
  s += walls();
  for (const auto& [x, y, v] : cells)
    s += cat("<rect x='", px(x - kCell / 2), "' y='", py(y - kCell / 2), "' width='",
             kCell * kPixels + 0.5, "' height='", kCell * kPixels + 0.5, "' fill='",
             colour(hi > lo ? (v - lo) / (hi - lo) : 1.0), "'/>\n");
  s += cat("<circle cx='", px(goal.x), "' cy='", py(goal.y),
           "' r='6' fill='none' stroke='red' stroke-width='3'/>\n");
  write_file_atomic(path, s + "</svg>\n");
}

}  // namespace gofresh::examples
