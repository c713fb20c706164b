// The RNet and graph stages of the example pipelines, cached in the output directory: a stage is
// reused when its key (stage_cache.hpp) matches the one its file carries as its label.
#pragma once

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include <gofresh/core/clock.hpp>
#include <gofresh/core/random.hpp>
#include <gofresh/graph/builder.hpp>
#include <gofresh/graph/graph_file.hpp>
#include <gofresh/graph/quality.hpp>
#include <gofresh/reachability/pair_sampler.hpp>
#include <gofresh/reachability/rnet.hpp>
#include <gofresh/reachability/trainer.hpp>

#include "files.hpp"
#include "run_config.hpp"
#include "stage_cache.hpp"

namespace gofresh::examples {

/// A stage's seed: its own when set, else the run's.
inline std::uint64_t stage_seed(std::uint64_t own, std::uint64_t run) {
  return own != 0 ? own : run;
}

/// The suffix of a run's RNet and graph files: "" for directed ones, "-undirected" for the
/// undirected ablation's, so both are kept side by side.
inline std::string stage_suffix(const RunConfig& c) {
  return c.rnet.sampler.directed && c.graph.directed ? "" : "-undirected";
}

/// Trains the RNet of `c.rnet` on `data`, or reloads DIR/rnet<suffix>.bin made for `key`.
/// Writes results["rnet"] (per-epoch losses and accuracy, also kept in DIR/rnet<suffix>.json).
inline SiameseRNet<float> run_rnet_stage(StageContext& ctx, const RunConfig& c,
                                         const EpisodeDataset& data, const nlohmann::json& key,
                                         nlohmann::json& results) {
  using nlohmann::json;
  const auto start = SteadyClock::now();
  const std::filesystem::path path = ctx.file("rnet", key, stage_suffix(c), ".bin");
  const std::filesystem::path meta = ctx.file("rnet", key, stage_suffix(c), ".json");
  SiameseRNet<float> rnet;
  json info;
  if (made_for(ctx.program, path, key, rnet_label, ctx.read_only())) {
    rnet = load_rnet<float>(path);
    if (std::filesystem::exists(meta)) info = read_json(meta);
    if (info.value("key", json()) != key) info = json::object();
    info["cached"] = true;
    std::fprintf(stderr, "%s: reusing %s\n", ctx.program.c_str(), path.c_str());
  } else {
    ctx.will_write();
    RNetTrainerConfig trainer = c.rnet.trainer;
    trainer.seed = stage_seed(trainer.seed, c.seed);
    Rng rng(trainer.seed);
    rnet = SiameseRNet<float>(c.rnet.model, rng);
    const PairSampler sampler(data, c.rnet.sampler);
    json epochs = json::array();
    train_rnet(rnet, data, sampler, trainer, [&](const RNetEpoch& m) {
      epochs.push_back({{"epoch", m.epoch},
                        {"train_loss", m.train_loss},
                        {"val_loss", m.val_loss},
                        {"val_accuracy", m.val_accuracy},
                        {"seconds", m.seconds}});
      std::fprintf(
          stderr, "%s: rnet epoch %lld/%lld  train loss %.4f  val loss %.4f  val acc %.4f\n",
          ctx.program.c_str(), static_cast<long long>(m.epoch + 1),
          static_cast<long long>(trainer.epochs), m.train_loss, m.val_loss, m.val_accuracy);
    });
    save_rnet(path, rnet, key.dump());
    info = {{"key", key}, {"epochs", epochs}, {"seconds", seconds_since(start)}};
    write_json(meta, info);
    info["cached"] = false;
  }
  info.erase("key");
  info["model"] = path.string();
  results["rnet"] = info;
  return rnet;
}

/// The memory of a run, and whether this run built it (rather than reloading it).
struct GraphStage {
  ReachabilityGraph memory;
  bool built = false;
};

/// Builds the memory of `c.graph`, or reloads DIR/graph<suffix>.bin made for `key`; a built
/// memory is also exported as DIR/graph<suffix>.npz. Writes results["graph"] (sizes, stage
/// timings and, with `quality`, how well it follows the environment).
inline GraphStage run_graph_stage(
    StageContext& ctx, const RunConfig& c, const FoldedRNet<float>& folded,
    const EpisodeDataset& data, const nlohmann::json& key,
    const std::function<nlohmann::json(const ReachabilityGraph&, const EpisodeDataset&)>& quality,
    nlohmann::json& results) {
  const auto start = SteadyClock::now();
  GraphBuilderConfig config = c.graph;
  config.seed = stage_seed(config.seed, c.seed);
  const std::filesystem::path path = ctx.file("graph", key, stage_suffix(c), ".bin");
  const std::filesystem::path meta = ctx.file("graph", key, stage_suffix(c), ".json");
  const std::filesystem::path npz = ctx.file("graph", key, stage_suffix(c), ".npz");
  GraphStage stage;
  ReachabilityGraph& memory = stage.memory;
  if (made_for(ctx.program, path, key, graph_label, ctx.read_only())) {
    memory = load_graph(path);
    std::fprintf(stderr, "%s: reusing %s\n", ctx.program.c_str(), path.c_str());
  } else {
    ctx.will_write();
    memory = build_graph(folded, data, config, [&](const std::string& line) {
      std::fprintf(stderr, "%s: graph: %s\n", ctx.program.c_str(), line.c_str());
    });
    save_graph(path, memory, key.dump());
    write_json(meta, {{"key", key}});
    stage.built = true;
  }
  if (!ctx.read_only() && (stage.built || !std::filesystem::exists(npz))) {
    ctx.will_write();
    export_graph_npz(npz, memory);
  }
  const auto& st = memory.stats;
  results["graph"] = {{"num_nodes", memory.num_nodes()},
                      {"num_edges", memory.num_edges()},
                      {"states_scanned", st.states_scanned},
                      {"states_reassigned", st.states_reassigned},
                      {"nodes_replaced", st.nodes_replaced},
                      {"transitions_used", st.transitions_used},
                      {"components_before_connection", st.components_before_connection},
                      {"connecting_edges", st.connecting_edges},
                      {"seconds", st.seconds_total()},
                      {"seconds_embed", st.seconds_embed},
                      {"seconds_nodes", st.seconds_nodes},
                      {"seconds_nearest", st.seconds_nearest},
                      {"seconds_edges", st.seconds_edges},
                      {"seconds_connect", st.seconds_connect},
                      {"seconds_paths", st.seconds_paths},
                      {"cached", !stage.built},
                      {"file", path.string()}};
  std::fprintf(stderr, "%s: graph of %d nodes, %lld edges (%.1f s)\n", ctx.program.c_str(),
               memory.num_nodes(), static_cast<long long>(memory.num_edges()),
               seconds_since(start));
  if (quality) results["graph"]["quality"] = quality(memory, data);
  return stage;
}

/// The generic part of graph.quality in results.json.
inline nlohmann::json graph_quality_json(const GraphQuality& q, double far_distance) {
  return {{"rank_correlation", q.rank_correlation},
          {"pairs", q.pairs},
          {"edges", q.edges},
          {"far_distance", far_distance},
          {"far_edges", q.far_edges},
          {"far_edge_share", q.far_edge_share},
          {"max_edge_distance", q.max_edge_distance}};
}

/// One line of the graph's quality for the log: the generic measures, then `extra`.
inline void print_graph_quality(const std::string& program, const nlohmann::json& q,
                                const std::string& extra = {}) {
  std::fprintf(stderr,
               "%s: graph quality: hops vs oracle rank correlation %.3f; %lld of %lld edges "
               "longer than %.3g%s\n",
               program.c_str(), q["rank_correlation"].get<double>(),
               q["far_edges"].get<long long>(), q["edges"].get<long long>(),
               q["far_distance"].get<double>(), extra.c_str());
}

}  // namespace gofresh::examples
