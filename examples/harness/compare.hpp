// Reading the result files of the example pipelines (results.json, metrics.jsonl) and comparing
// them: a table of final-state success per goal group and method (averaged over seeds), and the
// same as an SVG bar chart.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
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
  std::map<std::string, double> success_std;  // standard deviation over seeds (n - 1)
  double anytime = 0;
};

namespace detail {

// Flattens nested settings to dotted names ("policy.sac.alpha").
inline void flatten_settings(const nlohmann::json& j, const std::string& prefix,
                             std::map<std::string, std::string>& out) {
  for (const auto& [k, v] : j.items()) {
    const std::string name = prefix.empty() ? k : prefix + "." + k;
    if (v.is_object())
      flatten_settings(v, name, out);
    else
      out[name] = v.dump();
  }
}

}  // namespace detail

/// The settings of one evaluation of a run that tell it apart from others: the run's
/// configuration by dotted name ("policy.gofresh.rnet_weight") but for the seed and the
/// method, and the evaluation's planner.
inline std::map<std::string, std::string> run_settings(const nlohmann::json& j,
                                                       const nlohmann::json& eval) {
  std::map<std::string, std::string> s;
  if (j.contains("config") && j["config"].is_object()) detail::flatten_settings(j["config"], "", s);
  // Results of earlier versions kept the method and the thread count in the config.
  for (const char* k : {"seed", "threads", "method", "policy.method"}) s.erase(k);
  s["planner"] = eval.contains("planner") && eval["planner"].is_string()
                     ? eval["planner"].get<std::string>()
                     : "none";
  return s;
}

namespace detail {

/// A number of a results file at `path` (a JSON pointer).
/// @throws IoError naming the file and the entry when it is missing or not a number.
inline double number_at(const nlohmann::json& j, const std::string& path, const std::string& file) {
  const nlohmann::json::json_pointer pointer(path);
  if (!j.contains(pointer) || !j.at(pointer).is_number())
    throw IoError(cat(file, ": '", path, "' is ",
                      j.contains(pointer) ? cat("not a number (", j.at(pointer).type_name(), ")")
                                          : std::string("missing"),
                      "; is it a results file of this program?"));
  return j.at(pointer).get<double>();
}

}  // namespace detail

/// Reads results.json files and averages them per method and setting, in the order they first
/// appear: runs are seeds of one row when everything but their seed matches; settings that
/// differ between the files of one method (a planner, the graph's rule, the dataset size...)
/// name its rows (the method families' own hyper-parameters do not).
/// A file's evaluation with the planner ("eval_planned") is a row of its own. One evaluation of
/// one trained policy counts once, however many files hold it (a results.json and an
/// --eval-only file of the same goals, or a file given twice), with a note on stderr.
/// @throws IoError naming a file without evaluation results or with an entry that is not a
/// number.
/// `normalize_config` (optional) rewrites each file's config before its settings are compared,
/// e.g. with_defaults, so that files of an earlier version, which lack the settings added
/// since, are not told apart by them.
inline std::vector<MethodSummary> summarize_results(
    const std::vector<std::string>& files, const std::string& groups_key,
    const std::function<nlohmann::json(const nlohmann::json&)>& normalize_config = {}) {
  struct Evaluation {
    const nlohmann::json* run;
    nlohmann::json eval;
    std::string file;
  };
  std::vector<nlohmann::json> runs;
  runs.reserve(files.size());
  for (const auto& file : files) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_file(file));
    } catch (const nlohmann::json::exception& e) {
      throw IoError(cat(file, ": not a results file (", e.what(), ")"));
    }
    if (!j.is_object() || !j.contains("eval") || !j.contains("policy") || !j["eval"].is_object() ||
        !j["policy"].is_object())
      throw IoError(cat(file, ": no 'eval' results (was the policy stage run?)"));
    if (!j["policy"].contains("method") || !j["policy"]["method"].is_string())
      throw IoError(cat(file, ": 'policy.method' is missing or not a string"));
    if (normalize_config && j.contains("config")) j["config"] = normalize_config(j["config"]);
    if (!j.contains("config") || !j["config"].is_object() || !j["config"].contains("seed") ||
        !j["config"]["seed"].is_number_unsigned())
      throw IoError(cat(file, ": 'config.seed' is missing or not a non-negative integer"));
    runs.push_back(std::move(j));
  }
  std::vector<Evaluation> evals;
  std::map<std::string, std::string> seen;  // identity -> the file that had it first
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& j = runs[i];
    std::vector<nlohmann::json> of_run = {j["eval"]};
    if (j.contains("eval_planned") && j["eval_planned"].is_object())
      of_run.push_back(j["eval_planned"]);
    std::error_code ec;
    const auto canonical = std::filesystem::weakly_canonical(files[i], ec);
    for (const auto& e : of_run) {
      // The same policy (its id, or the file itself for results without one), evaluated with
      // the same planner on the same goals.
      const auto& policy = j["policy"];
      const std::string who = policy.contains("id") && policy["id"].is_string()
                                  ? policy["id"].get<std::string>()
                                  : (ec ? files[i] : canonical.string());
      nlohmann::json identity = {{"policy", who},
                                 {"settings", run_settings(j, e)},
                                 {"seed", j["config"]["seed"]},
                                 {"episodes", e.value("episodes", nlohmann::json())},
                                 {"epoch", e.value("epoch", nlohmann::json())}};
      const std::string id = identity.dump();
      if (const auto it = seen.find(id); it != seen.end()) {
        std::fprintf(stderr,
                     "compare: %s holds the same evaluation of the same policy as %s; counted "
                     "once\n",
                     files[i].c_str(), it->second.c_str());
        continue;
      }
      seen[id] = files[i];
      evals.push_back({&j, e, files[i]});
    }
  }

  std::vector<MethodSummary> out;
  std::map<std::string, std::size_t> index;
  std::map<std::string, std::map<std::string, std::vector<double>>> values;
  std::map<std::string, std::vector<double>> anytime;
  // Each evaluation's settings, once; per method: setting -> distinct values, and how many of
  // the method's evaluations have the setting.
  std::vector<std::map<std::string, std::string>> settings_of;
  std::map<std::string, std::map<std::string, std::map<std::string, bool>>> values_of;
  std::map<std::string, std::map<std::string, std::size_t>> having;
  std::map<std::string, std::size_t> evals_of;
  for (const auto& ev : evals) {
    settings_of.push_back(run_settings(*ev.run, ev.eval));
    const std::string method = (*ev.run)["policy"]["method"].get<std::string>();
    ++evals_of[method];
    for (const auto& [k, v] : settings_of.back()) {
      values_of[method][k][v] = true;
      ++having[method][k];
    }
  }
  for (std::size_t e = 0; e < evals.size(); ++e) {
    const auto& ev = evals[e];
    const auto& j = *ev.run;
    const auto& settings = settings_of[e];
    std::string label = j["policy"]["method"].get<std::string>();
    std::string differs;
    for (const auto& [k, vs] : values_of[label]) {
      const bool everywhere = having[label][k] == evals_of[label];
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
      out.push_back({method, {}, {}, {}, {}, {}, 0});
    }
    const nlohmann::json wrapped = {{"eval", ev.eval}};
    out[index[method]].seeds.push_back(j["config"]["seed"].get<std::uint64_t>());
    values[method]["all"].push_back(detail::number_at(wrapped, "/eval/final/success", ev.file));
    anytime[method].push_back(detail::number_at(wrapped, "/eval/anytime/success", ev.file));
    if (ev.eval.contains(groups_key) && ev.eval[groups_key].is_object())
      for (const auto& [group, v] : ev.eval[groups_key].items())
        values[method][group].push_back(detail::number_at(
            wrapped, cat("/eval/", groups_key, "/", group, "/final/success"), ev.file));
  }
  for (auto& m : out) {
    for (const auto& [group, v] : values[m.method]) {
      double sum = 0;
      for (double x : v) sum += x;
      const double mean = sum / static_cast<double>(v.size());
      double squares = 0;
      for (double x : v) squares += (x - mean) * (x - mean);
      m.success[group] = mean;
      m.success_std[group] =
          v.size() > 1 ? std::sqrt(squares / static_cast<double>(v.size() - 1)) : 0.0;
      m.success_min[group] = *std::min_element(v.begin(), v.end());
      m.success_max[group] = *std::max_element(v.begin(), v.end());
    }
    double sum = 0;
    for (double x : anytime[m.method]) sum += x;
    m.anytime = sum / static_cast<double>(anytime[m.method].size());
  }
  return out;
}

namespace detail {

// A JSON value without its timings ("seconds" keys), so that two runs of the same work compare
// equal.
inline nlohmann::json without_timings(nlohmann::json j) {
  if (j.is_object()) {
    j.erase("seconds");
    for (auto& [k, v] : j.items()) v = without_timings(v);
  }
  return j;
}

}  // namespace detail

/// The rows of a comparison and, per file, the trained policy and its evaluations (without
/// timings): the same work gives the same JSON, byte for byte.
/// @throws IoError naming a file that cannot be read.
inline nlohmann::json comparison_json(const std::vector<MethodSummary>& rows,
                                      const std::vector<std::string>& files) {
  nlohmann::json j = {{"rows", nlohmann::json::array()}, {"runs", nlohmann::json::array()}};
  for (const auto& r : rows)
    j["rows"].push_back({{"row", r.method},
                         {"seeds", r.seeds},
                         {"success", r.success},
                         {"success_std", r.success_std},
                         {"anytime", r.anytime}});
  for (const auto& file : files) {
    const nlohmann::json run = nlohmann::json::parse(read_file(file), nullptr, false);
    nlohmann::json entry = {{"file", file}};
    if (run.is_object()) {
      if (run.contains("policy") && run["policy"].is_object())
        entry["policy"] = run["policy"].value("id", nlohmann::json());
      for (const char* k : {"eval", "eval_planned"})
        if (run.contains(k)) entry[k] = detail::without_timings(run[k]);
    }
    j["runs"].push_back(entry);
  }
  return j;
}

/// The lines of a metrics.jsonl file of the epochs before `epochs` (a resumed run keeps them).
/// @throws IoError naming the file and line of a line that is not a JSON object with an
/// integer "epoch".
inline std::vector<std::string> read_metric_lines(const std::filesystem::path& path, Index epochs) {
  std::vector<std::string> lines;
  if (!std::filesystem::exists(path)) return lines;
  std::istringstream in(read_file(path));
  Index number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    if (line.empty()) continue;
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    const auto epoch = j.is_object() ? j.find("epoch") : j.end();
    if (j.is_discarded() || !j.is_object() || epoch == j.end() || !epoch->is_number_integer())
      throw IoError(cat(path.string(), ":", number,
                        ": not a metrics line (a JSON object with an integer \"epoch\"); "
                        "remove the file to resume without the losses of earlier epochs"));
    if (epoch->get<Index>() < epochs) lines.push_back(line);
  }
  return lines;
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

/// A Markdown table: one row per method, final success per group and overall (mean ± standard
/// deviation over seeds), anytime.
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
      char buf[48];
      if (!m.success.contains(g))
        std::snprintf(buf, sizeof buf, " - |");
      else if (m.seeds.size() > 1)
        std::snprintf(buf, sizeof buf, " %.3f ± %.3f |", m.success.at(g), m.success_std.at(g));
      else
        std::snprintf(buf, sizeof buf, " %.3f |", m.success.at(g));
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
