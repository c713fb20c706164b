// memory_files: save a graph memory, load it back, and export it for numpy.
//
//   memory_files [EPISODES [RNET_EPOCHS]]   (defaults 200 5)
//
// A memory is one versioned, checksummed file (save_graph, written to a temporary name and
// renamed) with a label of your own, such as what it was made from; load_graph checks every size
// and index; export_graph_npz writes nodes, edges and hop counts for numpy.
#include <gofresh/gofresh.hpp>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>

int main(int argc, char** argv) try {
  using namespace gofresh;
  const Index episodes = argc > 1 ? std::atol(argv[1]) : 200;
  const Index rnet_epochs = argc > 2 ? std::atol(argv[2]) : 5;

  const EpisodeDataset data =
      envs::generate_umaze_dataset({.episodes = episodes, .length = 500, .seed = 0});
  Rng rng(0);
  SiameseRNet<float> rnet(envs::umaze_rnet_config(), rng);
  (void)train_rnet(rnet, data, PairSampler(data, {.tau_reach = 5}),
                   {.epochs = rnet_epochs, .train_pairs = 100000, .val_pairs = 10000});
  const FoldedRNet<float> model = rnet.fold();
  const ReachabilityGraph memory = build_graph(model, data, {.capacity = 1000});

  const auto dir = std::filesystem::temp_directory_path() / "gofresh_memory_files";
  std::filesystem::create_directories(dir);
  save_graph(dir / "memory.bin", memory, "U-maze, seed 0");
  const ReachabilityGraph back = load_graph(dir / "memory.bin");
  std::printf("saved and loaded %s: %d nodes, %lld edges, label '%s', built with capacity %lld\n",
              (dir / "memory.bin").c_str(), back.num_nodes(),
              static_cast<long long>(back.num_edges()), graph_label(dir / "memory.bin").c_str(),
              static_cast<long long>(back.built_with ? back.built_with->capacity : -1));
  bool same = back.num_nodes() == memory.num_nodes() && back.num_edges() == memory.num_edges() &&
              back.nn_out == memory.nn_out && back.nn_in == memory.nn_in;
  for (Vertex u = 0; same && u < memory.num_nodes(); ++u)
    for (Vertex v = 0; same && v < memory.num_nodes(); ++v)
      same = back.paths.hops(u, v) == memory.paths.hops(u, v);
  std::printf("the loaded memory is %s\n", same ? "the same" : "DIFFERENT");

  export_graph_npz(dir / "memory.npz", memory);
  std::printf("exported %s (numpy: np.load(...)['edges'])\n", (dir / "memory.npz").c_str());
  return same ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "memory_files: error: %s\n", e.what());
  return 1;
}
