// Comparing result files of the example pipelines: a table of final-state success per goal
// group and method (averaged over seeds), and the same as an SVG bar chart.
#pragma once

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <gofresh/core/archive.hpp>
#include <gofresh/core/config.hpp>

namespace gofresh::examples {

/// Mean final success per group ("all" for the overall value) of one method over its runs.
struct MethodSummary {
  std::string method;
  std::vector<std::uint64_t> seeds;
  std::map<std::string, double> success;  // group -> mean final success
  std::map<std::string, double> success_min, success_max;
  double anytime = 0;
};

/// The settings of a run that tell it apart from others: its configuration but for the seed,
/// the thread count and the method, and the evaluation's planner.
inline std::map<std::string, std::string> run_settings(const nlohmann::json& j) {
  std::map<std::string, std::string> s;
  if (j.contains("config"))
    for (const auto& [k, v] : j["config"].items())
      if (k != "seed" && k != "threads" && k != "method") s[k] = v.dump();
  const auto& eval = j.at("eval");
  s["planner"] = eval.contains("planner") ? eval.at("planner").get<std::string>() : "none";
  return s;
}

/// Reads results.json files and averages them per method and setting, in the order they first
/// appear: runs are seeds of one row when everything but their seed matches; settings that
/// differ between the files (a planner, the graph's rule, the dataset size...) name the rows.
/// @throws IoError naming a file without evaluation results.
inline std::vector<MethodSummary> summarize_results(const std::vector<std::string>& files,
                                                    const std::string& groups_key) {
  std::vector<MethodSummary> out;
  std::map<std::string, std::size_t> index;
  std::map<std::string, std::map<std::string, std::vector<double>>> values;
  std::map<std::string, std::vector<double>> anytime;
  std::vector<nlohmann::json> runs;
  for (const auto& file : files) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_file(file));
    } catch (const nlohmann::json::exception& e) {
      throw IoError(cat(file, ": not a results file (", e.what(), ")"));
    }
    if (!j.contains("eval") || !j.contains("policy"))
      throw IoError(cat(file, ": no 'eval' results (was the policy stage run?)"));
    runs.push_back(j);
  }
  std::map<std::string, std::map<std::string, bool>> values_of;  // setting -> distinct values
  for (const auto& j : runs)
    for (const auto& [k, v] : run_settings(j)) values_of[k][v] = true;
  for (const auto& j : runs) {
    const auto settings = run_settings(j);
    std::string label = j.at("policy").at("method").get<std::string>();
    std::string differs;
    for (const auto& [k, vs] : values_of) {
      const bool everywhere = std::all_of(runs.begin(), runs.end(), [&](const nlohmann::json& r) {
        return run_settings(r).contains(k);
      });
      if (vs.size() < 2 && everywhere) continue;
      const auto it = settings.find(k);
      std::string v = it == settings.end() ? "-" : it->second;
      v.erase(std::remove(v.begin(), v.end(), '"'), v.end());
      differs += cat(differs.empty() ? "" : ", ", k, "=", v);
    }
    if (!differs.empty()) label += " [" + differs + "]";
    const std::string& method = label;
    if (!index.contains(method)) {
      index[method] = out.size();
      out.push_back({method, {}, {}, {}, {}, 0});
    }
    out[index[method]].seeds.push_back(j["config"]["seed"].get<std::uint64_t>());
    values[method]["all"].push_back(j["eval"]["final"]["success"].get<double>());
    anytime[method].push_back(j["eval"]["anytime"]["success"].get<double>());
    for (const auto& [group, v] : j["eval"][groups_key].items())
      values[method][group].push_back(v["final"]["success"].get<double>());
  }
  for (auto& m : out) {
    for (const auto& [group, v] : values[m.method]) {
      double sum = 0;
      for (double x : v) sum += x;
      m.success[group] = sum / static_cast<double>(v.size());
      m.success_min[group] = *std::min_element(v.begin(), v.end());
      m.success_max[group] = *std::max_element(v.begin(), v.end());
    }
    double sum = 0;
    for (double x : anytime[m.method]) sum += x;
    m.anytime = sum / static_cast<double>(anytime[m.method].size());
  }
  return out;
}

/// Groups in display order: the groups of the first method, then "all".
inline std::vector<std::string> display_groups(const std::vector<MethodSummary>& ms) {
  std::vector<std::string> groups;
  if (ms.empty()) return groups;
  for (const auto& [g, v] : ms.front().success)
    if (g != "all") groups.push_back(g);
  groups.push_back("all");
  return groups;
}

/// A Markdown table: one row per method, final success per group and overall, anytime.
inline std::string results_table(const std::vector<MethodSummary>& ms, const std::string& label) {
  const auto groups = display_groups(ms);
  std::string s = "| method | seeds |";
  std::string rule = "|---|---|";
  for (const auto& g : groups) {
    s += g == "all" ? std::string(" overall |") : cat(" ", label, " ", g, " |");
    rule += "---|";
  }
  s += " anytime |\n" + rule + "---|\n";
  for (const auto& m : ms) {
    s += cat("| ", m.method, " | ", m.seeds.size(), " |");
    for (const auto& g : groups) {
      char buf[32];
      std::snprintf(buf, sizeof buf, " %.3f |", m.success.contains(g) ? m.success.at(g) : 0.0);
      s += buf;
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, " %.3f |\n", m.anytime);
    s += buf;
  }
  return s;
}

/// A grouped bar chart of mean final success per group and method, with min-max whiskers
/// over seeds.
inline void draw_comparison_svg(const std::filesystem::path& path,
                                const std::vector<MethodSummary>& ms, const std::string& label) {
  static constexpr std::array<const char*, 6> kColours = {"#d62728", "#1f77b4", "#2ca02c",
                                                          "#ff7f0e", "#9467bd", "#8c564b"};
  const auto groups = display_groups(ms);
  const double bar = 18, gap = 24, left = 50, top = 30, height = 240;
  const double group_width = bar * static_cast<double>(ms.size()) + gap;
  const double width = left + group_width * static_cast<double>(groups.size()) + 140;
  std::string s = cat("<svg xmlns='http://www.w3.org/2000/svg' width='", width, "' height='",
                      top + height + 50, "'>\n<rect width='100%' height='100%' fill='white'/>\n",
                      "<text x='", left, "' y='18' font-family='sans-serif' font-size='14'>",
                      "final-state success per ", label, "</text>\n");
  for (int t = 0; t <= 4; ++t) {
    const double y = top + height - height * t / 4.0;
    s += cat("<line x1='", left, "' x2='", width - 140, "' y1='", y, "' y2='", y,
             "' stroke='#ddd'/>\n<text x='", left - 30, "' y='", y + 4,
             "' font-family='sans-serif' font-size='11'>", t / 4.0, "</text>\n");
  }
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    const double x0 = left + gap / 2 + group_width * static_cast<double>(gi);
    for (std::size_t mi = 0; mi < ms.size(); ++mi) {
      const auto& m = ms[mi];
      if (!m.success.contains(groups[gi])) continue;
      const double v = m.success.at(groups[gi]);
      const double x = x0 + bar * static_cast<double>(mi);
      s += cat("<rect x='", x, "' y='", top + height * (1 - v), "' width='", bar - 2, "' height='",
               height * v, "' fill='", kColours[mi % kColours.size()], "'/>\n");
      const double lo = m.success_min.at(groups[gi]), hi = m.success_max.at(groups[gi]);
      s += cat("<line x1='", x + bar / 2 - 1, "' x2='", x + bar / 2 - 1, "' y1='",
               top + height * (1 - lo), "' y2='", top + height * (1 - hi), "' stroke='black'/>\n");
    }
    s += cat(
        "<text x='", x0, "' y='", top + height + 18, "' font-family='sans-serif' font-size='12'>",
        groups[gi] == "all" ? std::string("overall") : cat(label, " ", groups[gi]), "</text>\n");
  }
  for (std::size_t mi = 0; mi < ms.size(); ++mi) {
    const double y = top + 16 * static_cast<double>(mi);
    s += cat("<rect x='", width - 130, "' y='", y, "' width='12' height='12' fill='",
             kColours[mi % kColours.size()], "'/><text x='", width - 112, "' y='", y + 11,
             "' font-family='sans-serif' font-size='12'>", ms[mi].method, " (", ms[mi].seeds.size(),
             ")</text>\n");
  }
  write_file_atomic(path, s + "</svg>\n");
}

}  // namespace gofresh::examples
