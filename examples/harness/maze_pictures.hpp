// SVG pictures of a maze (the U-maze, or any maze of wall cells through MazeCanvas): the graph
// memory over the walls, episodes with their waypoints, and reward heatmaps toward a goal (the
// paper's Figure 3 b, c).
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

/// The area a picture shows and its walls, in maze units.
struct MazeCanvas {
  double x0 = 0, y0 = 0;                     ///< the corner with the smallest x and y
  double width = 1, height = 1;              ///< the area's size
  double pixels = 12.0;                      ///< per maze unit
  std::vector<std::array<double, 4>> walls;  ///< x, y, width, height of each wall rectangle
  std::function<bool(double, double)> free;  ///< where a heatmap has values

  [[nodiscard]] double px(double x) const { return (x - x0) * pixels; }
  // SVG y grows downward; the mazes' y grows "down the grid" with the row, so rows are drawn
  // in grid order with row 0 at the top.
  [[nodiscard]] double py(double y) const { return (y - y0) * pixels; }
};

/// The U-maze: its wall cells over 36 x 36 units.
inline MazeCanvas umaze_canvas() {
  MazeCanvas c;
  c.x0 = -6.0;
  c.y0 = -30.0;
  c.width = c.height = 36.0;
  for (int i = 0; i < envs::UMaze::kRows; ++i)
    for (int j = 0; j < envs::UMaze::kCols; ++j) {
      if (!envs::UMaze::is_wall_cell(i, j)) continue;
      const auto centre = envs::UMaze::cell_centre(i, j);
      c.walls.push_back({centre.x - 2, centre.y - 2, 4, 4});
    }
  c.free = [](double x, double y) { return envs::UMaze::is_valid(x, y); };
  return c;
}

namespace detail {

inline std::string header(const MazeCanvas& c, const std::string& title) {
  const double w = c.width * c.pixels, h = c.height * c.pixels;
  return cat("<svg xmlns='http://www.w3.org/2000/svg' width='", w, "' height='", h + 24,
             "' viewBox='0 0 ", w, " ", h + 24,
             "'>\n<rect width='100%' height='100%' fill='white'/>\n", "<text x='6' y='", h + 17,
             "' font-family='sans-serif' font-size='14'>", title, "</text>\n");
}

inline std::string walls(const MazeCanvas& c) {
  std::string s;
  for (const auto& [x, y, w, h] : c.walls)
    s += cat("<rect x='", c.px(x), "' y='", c.py(y), "' width='", w * c.pixels, "' height='",
             h * c.pixels, "' fill='#555'/>\n");
  return s;
}

inline std::string goal_mark(const MazeCanvas& c, envs::Point2 goal) {
  return cat("<circle cx='", c.px(goal.x), "' cy='", c.py(goal.y),
             "' r='6' fill='none' stroke='red' stroke-width='3'/>\n");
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

/// The maze walls, the goals, and episodes driven toward them (paths as lines, waypoints as
/// numbered dots), with a legend.
inline void draw_episodes_svg(const std::filesystem::path& path, const std::string& title,
                              const MazeCanvas& c, const std::vector<envs::Point2>& goals,
                              const std::vector<EpisodeTrace>& episodes) {
  using namespace detail;
  std::string s = header(c, title);
  s += walls(c);
  for (std::size_t k = 0; k < episodes.size(); ++k) {
    const auto& e = episodes[k];
    std::string points;
    for (const auto& p : e.path) points += cat(c.px(p.x), ",", c.py(p.y), " ");
    s += cat("<polyline points='", points, "' fill='none' stroke='", e.colour,
             "' stroke-width='2'/>\n");
    for (std::size_t w = 0; w < e.waypoints.size(); ++w) {
      const auto& p = e.waypoints[w];
      s += cat("<circle cx='", c.px(p.x), "' cy='", c.py(p.y), "' r='4' fill='", e.colour,
               "' fill-opacity='0.5'/><text x='", c.px(p.x) + 5, "' y='", c.py(p.y) - 4,
               "' font-family='sans-serif' font-size='9'>", w + 1, "</text>\n");
    }
    if (!e.path.empty())
      s += cat("<circle cx='", c.px(e.path.front().x), "' cy='", c.py(e.path.front().y),
               "' r='4' fill='black'/>\n");
    s += cat("<rect x='", 10, "' y='", 10 + 18 * static_cast<double>(k),
             "' width='12' height='12' fill='", e.colour, "'/><text x='28' y='",
             21 + 18 * static_cast<double>(k), "' font-family='sans-serif' font-size='12'>",
             e.label, "</text>\n");
  }
  for (const auto& goal : goals) s += goal_mark(c, goal);
  write_file_atomic(path, s + "</svg>\n");
}

/// The U-maze walls, one goal, and episodes driven toward it.
inline void draw_episodes_svg(const std::filesystem::path& path, const std::string& title,
                              envs::Point2 goal, const std::vector<EpisodeTrace>& episodes) {
  draw_episodes_svg(path, title, umaze_canvas(), {goal}, episodes);
}

/// The maze walls with the graph's nodes (coloured by `node_colour` of their observation) and
/// edges.
inline void draw_graph_svg(const std::filesystem::path& path, const ReachabilityGraph& g,
                           const MazeCanvas& c,
                           const std::function<std::string(const Vector<float>&)>& node_colour) {
  using namespace detail;
  std::string s =
      header(c, cat("graph memory: ", g.num_nodes(), " nodes, ", g.num_edges(), " edges"));
  s += walls(c);
  for (Vertex u = 0; u < g.num_nodes(); ++u)
    for (const Vertex v : g.out_edges(u)) {
      const auto& a = g.node(u).observation;
      const auto& b = g.node(v).observation;
      s += cat("<line x1='", c.px(a(0)), "' y1='", c.py(a(1)), "' x2='", c.px(b(0)), "' y2='",
               c.py(b(1)), "' stroke='#999' stroke-width='0.6' stroke-opacity='0.6'/>\n");
    }
  for (Vertex u = 0; u < g.num_nodes(); ++u) {
    const auto& o = g.node(u).observation;
    s += cat("<circle cx='", c.px(o(0)), "' cy='", c.py(o(1)), "' r='2.5' fill='", node_colour(o),
             "'/>\n");
  }
  write_file_atomic(path, s + "</svg>\n");
}

/// The U-maze walls with the graph's nodes (coloured by room) and edges.
inline void draw_graph_svg(const std::filesystem::path& path, const ReachabilityGraph& g) {
  static constexpr std::array<const char*, 5> kRoom = {"#000", "#1f77b4", "#2ca02c", "#ff7f0e",
                                                       "#d62728"};
  draw_graph_svg(path, g, umaze_canvas(), [](const Vector<float>& o) {
    return std::string(kRoom[static_cast<std::size_t>(envs::UMaze::room_of(o(0), o(1)))]);
  });
}

/// A heatmap of `value(x, y)` over the canvas' free space (0.5-unit cells), low values dark,
/// with the goal marked.
inline void draw_heatmap_svg(const std::filesystem::path& path, const std::string& title,
                             envs::Point2 goal, const std::function<double(double, double)>& value,
                             const MazeCanvas& c = umaze_canvas()) {
  using namespace detail;
  constexpr double kCell = 0.5;
  std::vector<std::array<double, 3>> cells;
  double lo = INFINITY, hi = -INFINITY;
  for (double y = c.y0 + kCell / 2; y < c.y0 + c.height; y += kCell)
    for (double x = c.x0 + kCell / 2; x < c.x0 + c.width; x += kCell) {
      if (!c.free(x, y)) continue;
      const double v = value(x, y);
      cells.push_back({x, y, v});
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  std::string s =
      header(c, cat(title, " (", detail::significant(lo), " .. ", detail::significant(hi), ")"));
  s += walls(c);
  for (const auto& [x, y, v] : cells)
    s += cat("<rect x='", c.px(x - kCell / 2), "' y='", c.py(y - kCell / 2), "' width='",
             kCell * c.pixels + 0.5, "' height='", kCell * c.pixels + 0.5, "' fill='",
             colour(hi > lo ? (v - lo) / (hi - lo) : 1.0), "'/>\n");
  s += goal_mark(c, goal);
  write_file_atomic(path, s + "</svg>\n");
}

}  // namespace gofresh::examples
