/// @file
/// Loading and saving EpisodeDataset in the file layouts the field uses.
///
/// 1. Per-episode directory (the GO-FRESH reference and ExoRL): one `.npz` per episode with
///    `observation` (T+1, d), `action` (T+1, a) where action[0] is a dummy and action[t] led
///    from obs[t-1] to obs[t], and optionally `physics` (T+1, p). Files are taken in file-name
///    order, hidden files skipped.
/// 2. OGBench single `.npz`, as OGBench's data-generation scripts write it: flat
///    `observations` (N, d), `actions` (N, a) and `terminals` (N,; bool, or any number type),
///    where terminals[i] marks the last state of an episode and action i leads from obs i to
///    obs i + 1 within an episode (the action at a terminal is unused); optionally `qpos`
///    (N, nq) and `qvel` (N, nv), the simulator states, loaded as EpisodeDataset's simulator
///    state [qpos; qvel]. A file that also has `next_observations` (N, d) is in OGBench's
///    "regular" form instead, one row per transition: terminals[i] marks an episode's last
///    transition, whose `next_observations` row is the episode's last state (its simulator
///    state is not stored, so `qpos` / `qvel` are not loaded from such a file).
#pragma once

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "gofresh/core/config.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/data/action_range.hpp"
#include "gofresh/data/episode_dataset.hpp"
#include "gofresh/io/npz.hpp"

namespace gofresh::io {

/// What the loaders do with the actions they read.
struct DatasetLoadOptions {
  /// Actions must lie in [-action_bound, action_bound] (1: the tanh actor's range, which SAC's
  /// policies act in); 0 accepts any.
  float action_bound = 1.0f;
  /// When set, actions are first mapped from this range to [-1, 1]
  /// (EpisodeDataset::rescale_actions): for data recorded in the robot's own units.
  std::optional<ActionRange> rescale_from = std::nullopt;
};

namespace detail {

// Applies `options` to a loaded dataset; `source` names it in messages.
inline EpisodeDataset finish_load(EpisodeDataset data, const DatasetLoadOptions& options,
                                  const std::string& source) {
  try {
    if (options.rescale_from)
      data.rescale_actions(options.rescale_from->low, options.rescale_from->high);
    if (options.action_bound > 0) check_action_bound(data, options.action_bound, source);
  } catch (const std::invalid_argument& error) {
    const std::string what = error.what();
    throw IoError(what.starts_with(source) ? what : cat(source, ": ", what));
  }
  return data;
}

}  // namespace detail

namespace detail {

struct EpisodeArrays {
  Matrix<float> obs, act, sim;
};

inline EpisodeArrays read_episode_file(const std::filesystem::path& path) {
  const Npz npz = read_npz(path);
  const NpyArray& obs = npz.at("observation", {-1, -1});
  const Index states = obs.shape[0];
  if (states < 2)
    throw IoError(cat(path.string(), ": entry 'observation' has ", states,
                      " states, an episode needs at least 2"));
  const NpyArray& act = npz.at("action", {states, -1});
  EpisodeArrays e;
  e.obs = obs.as_matrix<float>(cat(path.string(), ": observation"));
  // Drop the dummy action[0]: our action t leads from state t to t + 1.
  e.act = act.as_matrix<float>(cat(path.string(), ": action")).rightCols(states - 1);
  if (npz.contains("physics"))
    e.sim = npz.at("physics", {states, -1}).as_matrix<float>(cat(path.string(), ": physics"));
  return e;
}

}  // namespace detail

/// The `.npz` files of a per-episode directory in the order they are loaded (by file name,
/// hidden files skipped).
/// @throws IoError if `dir` is not a readable directory.
[[nodiscard]] inline std::vector<std::filesystem::path> episode_files(
    const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw IoError(cat(dir.string(), ": not a directory"));
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || name[0] == '.' || entry.path().extension() != ".npz") continue;
    files.push_back(entry.path());
  }
  if (ec) throw IoError(cat(dir.string(), ": cannot list directory: ", ec.message()));
  std::sort(files.begin(), files.end(),
            [](const auto& a, const auto& b) { return a.filename() < b.filename(); });
  return files;
}

/// Loads a per-episode directory (layout 1), reading files in parallel.
/// @throws IoError naming the file and entry at fault, or if the directory has no episodes or
/// the episodes disagree in dimensions, or an action outside the bound.
[[nodiscard]] inline EpisodeDataset load_episode_directory(const std::filesystem::path& dir,
                                                           const DatasetLoadOptions& options = {}) {
  const auto files = episode_files(dir);
  if (files.empty()) throw IoError(cat(dir.string(), ": no .npz episode files"));
  std::vector<detail::EpisodeArrays> episodes(files.size());
  parallel_for(static_cast<Index>(files.size()), [&](Index i) {
    episodes[static_cast<std::size_t>(i)] =
        detail::read_episode_file(files[static_cast<std::size_t>(i)]);
  });
  const auto& first = episodes.front();
  EpisodeDataset data(first.obs.rows(), first.act.rows(), first.sim.rows());
  Index states = 0;
  for (const auto& e : episodes) states += e.obs.cols();
  data.reserve(static_cast<Index>(episodes.size()), states);
  for (std::size_t i = 0; i < episodes.size(); ++i) {
    auto& e = episodes[i];
    if (e.obs.rows() != data.obs_dim() || e.act.rows() != data.act_dim() ||
        e.sim.rows() != data.sim_dim())
      throw IoError(cat(files[i].string(), ": dimensions (obs ", e.obs.rows(), ", action ",
                        e.act.rows(), ", physics ", e.sim.rows(),
                        ") differ from the first file's (", data.obs_dim(), ", ", data.act_dim(),
                        ", ", data.sim_dim(), ")"));
    try {
      data.add_episode(e.obs, e.act, e.sim);
    } catch (const std::invalid_argument& error) {
      throw IoError(cat(files[i].string(), ": ", error.what()));
    }
    e = {};  // release as we go: peak memory stays near one copy of the dataset
  }
  return detail::finish_load(std::move(data), options, dir.string());
}

namespace detail {

/// Writes the episode files of save_episode_directory into an existing directory.
inline void write_episode_files(const EpisodeDataset& data, const std::filesystem::path& dir,
                                bool compress) {
  parallel_for(data.num_episodes(), [&](Index e) {
    const Index steps = data.episode_length(e);
    Npz npz;
    npz.set("observation", NpyArray::from_matrix(data.episode_observations(e)));
    Matrix<float> act = Matrix<float>::Zero(data.act_dim(), steps + 1);
    act.rightCols(steps) = data.episode_actions(e);
    npz.set("action", NpyArray::from_matrix(act));
    if (data.has_sim_states())
      npz.set("physics", NpyArray::from_matrix(data.episode_sim_states(e)));
    char name[64];
    std::snprintf(name, sizeof name, "episode_%06lld_%lld.npz", static_cast<long long>(e),
                  static_cast<long long>(steps));
    write_npz(dir / name, npz, compress);
  });
}

}  // namespace detail

namespace detail {
// Makes the directories `path` is to be written in.
inline void create_parent_directories(const std::filesystem::path& path) {
  const std::filesystem::path parent =
      path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  std::filesystem::create_directories(parent, ec);
  if (ec) throw IoError(cat(parent.string(), ": cannot create the directory (", ec.message(), ")"));
}
}  // namespace detail

/// Writes a dataset as a per-episode directory (layout 1) readable by the reference
/// implementation and by numpy: `episode_<index:06d>_<T>.npz` with float32 `observation`,
/// `action` (a zero action[0] prepended) and `physics` when the dataset has simulator states.
/// Files are written in parallel into a fresh directory beside `dir` (`dir.tmp-PID`), which is
/// renamed to `dir` once every file is written: `dir` holds a whole dataset or none, and an
/// existing dataset is never mixed with another.
/// @throws IoError if `dir` exists and is not an empty directory, or on a failed write (the
/// partial directory is removed).
inline void save_episode_directory(const EpisodeDataset& data, const std::filesystem::path& dir,
                                   bool compress = false) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && (!fs::is_directory(dir, ec) || !fs::is_empty(dir, ec)))
    throw IoError(
        cat(dir.string(), fs::is_directory(dir, ec)
                              ? ": the directory is not empty (a dataset there would mix with this "
                                "one); remove it or choose a new --out"
                              : ": exists and is not a directory; choose a new --out"));
  detail::create_parent_directories(dir);
  const fs::path tmp = dir.string() + ".tmp-" + std::to_string(current_process_id());
  fs::remove_all(tmp, ec);
  if (!fs::create_directory(tmp, ec) || ec)
    throw IoError(cat(tmp.string(), ": cannot create the directory (", ec.message(), ")"));
  try {
    detail::write_episode_files(data, tmp, compress);
    fs::remove(dir, ec);  // an empty directory, if any
    fs::rename(tmp, dir, ec);
    if (ec)
      throw IoError(
          cat(dir.string(), ": cannot rename ", tmp.string(), " to it (", ec.message(), ")"));
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

/// Loads an OGBench `.npz` (layout 2, either form) from its parsed arrays; `file` names it in
/// messages. Episodes of a single state (two terminals
/// in a row), which hold no transition, are skipped, as OGBench's loader yields no transition
/// from them.
/// @throws IoError naming the file and entry at fault, or an action outside the bound.
[[nodiscard]] inline EpisodeDataset load_ogbench(const Npz& npz, const std::string& file,
                                                 const DatasetLoadOptions& options = {}) {
  const NpyArray& obs_a = npz.at("observations", {-1, -1});
  const Index n = obs_a.shape[0];
  const Index d = obs_a.shape[1];
  const Matrix<float> rows = obs_a.as_matrix<float>(cat(file, ": observations"));
  const Matrix<float> act = npz.at("actions", {n, -1}).as_matrix<float>(cat(file, ": actions"));
  const Matrix<float> term = npz.at("terminals", {n}).as_matrix<float>(cat(file, ": terminals"));
  const bool regular = npz.contains("next_observations");

  // Per episode: its rows [first, last] of the file.
  std::vector<std::pair<Index, Index>> episodes;
  for (Index i = 0, first = 0; i < n; ++i)
    if (term(0, i) != 0.f || i + 1 == n) {
      episodes.emplace_back(first, i);
      first = i + 1;
    }

  Matrix<float> obs, transitions, sim;
  std::vector<Index> state_begin{0};
  if (regular) {
    const Matrix<float> next =
        npz.at("next_observations", {n, d}).as_matrix<float>(cat(file, ": next_observations"));
    const Index states = n + static_cast<Index>(episodes.size());
    obs.resize(d, states);
    transitions.resize(act.rows(), n);
    for (const auto& [first, last] : episodes) {
      const Index s0 = state_begin.back();
      const Index len = last - first + 1;
      obs.middleCols(s0, len) = rows.middleCols(first, len);
      obs.col(s0 + len) = next.col(last);
      transitions.middleCols(s0 - static_cast<Index>(state_begin.size()) + 1, len) =
          act.middleCols(first, len);
      for (Index i = first; i < last; ++i)
        if (next.col(i) != rows.col(i + 1))
          throw IoError(cat(file, ": next_observations row ", i, " differs from observations row ",
                            i + 1, " within an episode (terminals[", i, "] is 0)"));
      state_begin.push_back(s0 + len + 1);
    }
  } else {
    Matrix<float> qpos, qvel;
    if (npz.contains("qpos") != npz.contains("qvel"))
      throw IoError(cat(file, ": has '", npz.contains("qpos") ? "qpos" : "qvel", "' without '",
                        npz.contains("qpos") ? "qvel" : "qpos", "'"));
    if (npz.contains("qpos")) {
      qpos = npz.at("qpos", {n, -1}).as_matrix<float>(cat(file, ": qpos"));
      qvel = npz.at("qvel", {n, -1}).as_matrix<float>(cat(file, ": qvel"));
    }
    Index states = 0, with_transitions = 0;
    for (const auto& [first, last] : episodes)
      if (last > first) {
        states += last - first + 1;
        ++with_transitions;
      }
    if (with_transitions == 0)
      throw IoError(cat(file, ": no episode with a transition (all ", episodes.size(),
                        " episodes are a single state: is 'terminals' set on every row?)"));
    obs.resize(d, states);
    // One transition fewer than states in each kept episode; single-state episodes hold none.
    transitions.resize(act.rows(), states - with_transitions);
    if (qpos.size() > 0) sim.resize(qpos.rows() + qvel.rows(), states);
    Index kept = 0;
    for (const auto& [first, last] : episodes) {
      if (last == first) continue;  // a single state: no transition
      const Index s0 = state_begin.back();
      const Index len = last - first + 1;
      obs.middleCols(s0, len) = rows.middleCols(first, len);
      transitions.middleCols(s0 - kept, len - 1) = act.middleCols(first, len - 1);
      if (sim.size() > 0) {
        sim.block(0, s0, qpos.rows(), len) = qpos.middleCols(first, len);
        sim.block(qpos.rows(), s0, qvel.rows(), len) = qvel.middleCols(first, len);
      }
      state_begin.push_back(s0 + len);
      ++kept;
    }
  }
  if (state_begin.size() < 2) throw IoError(cat(file, ": no episode with a transition"));
  try {
    return detail::finish_load(EpisodeDataset::from_arrays(std::move(obs), std::move(transitions),
                                                           std::move(sim), std::move(state_begin)),
                               options, file);
  } catch (const std::invalid_argument& error) {
    throw IoError(cat(file, ": ", error.what()));
  }
}

/// Loads an OGBench `.npz` file (layout 2, either form); see the overload above.
/// @throws IoError naming the file and entry at fault.
[[nodiscard]] inline EpisodeDataset load_ogbench(const std::filesystem::path& path,
                                                 const DatasetLoadOptions& options = {}) {
  return load_ogbench(read_npz(path), path.string(), options);
}

/// How save_ogbench writes a dataset.
struct OgbenchWriteOptions {
  bool compress = false;  ///< deflate the arrays
  /// With simulator states: their first `qpos_dim` rows are written as `qpos`, the rest as
  /// `qvel` (the walker's are 9 + 9); 0 writes no simulator states.
  Index qpos_dim = 0;
};

/// Writes a dataset as OGBench's data-generation scripts do (layout 2, compact form): float32
/// `observations` and `actions` (the action stored at each terminal state is zero), bool
/// `terminals`, and float32 `qpos` / `qvel` when asked for; missing directories of `path` are
/// made.
/// @throws std::invalid_argument if qpos_dim is set and the dataset has fewer simulator state
/// entries.
inline void save_ogbench(const EpisodeDataset& data, const std::filesystem::path& path,
                         const OgbenchWriteOptions& options = {}) {
  GOFRESH_EXPECTS(options.qpos_dim >= 0 && options.qpos_dim <= data.sim_dim(),
                  cat("save_ogbench: qpos_dim ", options.qpos_dim, " for ", data.sim_dim(),
                      " simulator state entries"));
  const Index n = data.num_states();
  Matrix<float> act = Matrix<float>::Zero(data.act_dim(), n);
  Eigen::Matrix<bool, 1, Eigen::Dynamic> term = Eigen::Matrix<bool, 1, Eigen::Dynamic>::Zero(n);
  for (Index e = 0; e < data.num_episodes(); ++e) {
    const Index s0 = data.episode_state_begin(e);
    const Index steps = data.episode_length(e);
    act.middleCols(s0, steps) = data.episode_actions(e);
    term(0, s0 + steps) = true;
  }
  Npz npz;
  npz.set("observations", NpyArray::from_matrix(data.observations()));
  npz.set("actions", NpyArray::from_matrix(act));
  npz.set("terminals", NpyArray::from_matrix(term, true));
  if (options.qpos_dim > 0) {
    npz.set("qpos",
            NpyArray::from_matrix(Matrix<float>(data.sim_states().topRows(options.qpos_dim))));
    npz.set("qvel", NpyArray::from_matrix(Matrix<float>(
                        data.sim_states().bottomRows(data.sim_dim() - options.qpos_dim))));
  }
  detail::create_parent_directories(path);
  write_npz(path, npz, options.compress);
}

/// Loads either layout: a directory is read as layout 1, a file as layout 2.
[[nodiscard]] inline EpisodeDataset load_dataset(const std::filesystem::path& path,
                                                 const DatasetLoadOptions& options = {}) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw IoError(cat(path.string(), ": cannot read (", ec.message(), ")"));
  if (std::filesystem::is_directory(status)) return load_episode_directory(path, options);
  if (!std::filesystem::exists(status))
    throw IoError(cat(path.string(), ": no such file or directory"));
  return load_ogbench(path, options);
}

}  // namespace gofresh::io
