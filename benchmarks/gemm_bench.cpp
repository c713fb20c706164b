// The bare matrix products of an SAC update at batch 2048, to set its GFLOP/s against what the
// machine's products reach: Eigen's own kernel (as gofresh's layers call it, with their
// threading and chunking), and, where a threaded OpenBLAS is installed (see
// benchmarks/CMakeLists.txt), OpenBLAS's cblas_sgemm on the same shapes in the same binary,
// one OpenBLAS thread per call.
//
// The layers cut a batch into chunks of 256 columns (nn/batch_parallel.hpp), so the products
// of the 256-wide trunks are 256 x 256 x 256 blocks: forward W X, input gradient W^T dY and
// weight gradient dY X^T. BM_*Chunked runs the 2048 columns as those 8 blocks over
// gofresh's thread pool, as the layers do; BM_*Whole runs one 256 x 256 x 2048 product on
// one thread, the shape a plain implementation would hand to its BLAS.
//
// BM_LayersChunked runs the same blocks through the layers' own products (nn/gemm.hpp:
// Eigen's kernel and blocking, the packing buffers kept per thread); the *FreshPages runs fix
// malloc's mmap threshold below the packing buffers' 256 KB, so that every buffer Eigen
// allocates comes as fresh pages from the kernel and goes back at its free, which is what
// glibc's heap trimming does to some programs (it depends on what else they allocated).
//
// Reports GFLOP/s (2 M N K per product) in the counter "GFLOP/s".
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <gofresh/core/parallel.hpp>
#include <gofresh/core/random.hpp>
#include <gofresh/core/types.hpp>
#include <gofresh/nn/gemm.hpp>

#if defined(GOFRESH_BENCH_HAS_CBLAS)
#include <cblas.h>
#endif

namespace {

using gofresh::Index;
using gofresh::Matrix;

constexpr Index kWidth = 256;
constexpr Index kBatch = 2048;
constexpr Index kChunk = 256;

// Which of the three products of a Linear layer.
enum class Product { kForward, kInputGradient, kWeightGradient };

struct Operands {
  Matrix<float> w, x, dy, out, dw;
  std::vector<Matrix<float>> dw_parts;
  Operands() {
    gofresh::Rng rng(7);
    w.resize(kWidth, kWidth);
    x.resize(kWidth, kBatch);
    dy.resize(kWidth, kBatch);
    gofresh::fill_uniform(rng, w, -1.f, 1.f);
    gofresh::fill_uniform(rng, x, -1.f, 1.f);
    gofresh::fill_uniform(rng, dy, -1.f, 1.f);
    out.setZero(kWidth, kBatch);
    dw.setZero(kWidth, kWidth);
    dw_parts.assign(kBatch / kChunk, Matrix<float>::Zero(kWidth, kWidth));
  }
};

void set_rate(benchmark::State& state) {
  const double flops = 2.0 * static_cast<double>(kWidth * kWidth * kBatch);
  state.counters["GFLOP/s"] = benchmark::Counter(
      flops * static_cast<double>(state.iterations()) * 1e-9, benchmark::Counter::kIsRate);
}

void eigen_block(Operands& o, Product p, Index c0, Index n) {
  switch (p) {
    case Product::kForward:
      o.out.middleCols(c0, n).noalias() = o.w * o.x.middleCols(c0, n);
      break;
    case Product::kInputGradient:
      o.out.middleCols(c0, n).noalias() = o.w.transpose() * o.dy.middleCols(c0, n);
      break;
    case Product::kWeightGradient:
      o.dw_parts[static_cast<std::size_t>(c0 / kChunk)].noalias() =
          o.dy.middleCols(c0, n) * o.x.middleCols(c0, n).transpose();
      break;
  }
}

// The 2048 columns as 8 blocks over the thread pool, as the layers run them.
template <void (*Block)(Operands&, Product, Index, Index)>
void run_chunked(benchmark::State& state) {
  gofresh::set_num_threads(static_cast<int>(state.range(1)));
  const auto p = static_cast<Product>(state.range(0));
  Operands o;
  for (auto _ : state) {
    gofresh::parallel_for(kBatch / kChunk, [&](Index c) { Block(o, p, c * kChunk, kChunk); });
    benchmark::DoNotOptimize(o.out.data());
    benchmark::DoNotOptimize(o.dw_parts[0].data());
  }
  set_rate(state);
}

void BM_EigenChunked(benchmark::State& state) { run_chunked<eigen_block>(state); }

// The same products through nn/gemm.hpp, as the layers run them.
void layers_block(Operands& o, Product p, Index c0, Index n) {
  switch (p) {
    case Product::kForward:
      gofresh::nn::gemm_assign(o.out.middleCols(c0, n), o.w, o.x.middleCols(c0, n));
      break;
    case Product::kInputGradient:
      gofresh::nn::gemm_assign(o.out.middleCols(c0, n), o.w.transpose(), o.dy.middleCols(c0, n));
      break;
    case Product::kWeightGradient:
      gofresh::nn::gemm_assign(o.dw_parts[static_cast<std::size_t>(c0 / kChunk)],
                               o.dy.middleCols(c0, n), o.x.middleCols(c0, n).transpose());
      break;
  }
}

void BM_LayersChunked(benchmark::State& state) { run_chunked<layers_block>(state); }

// Every allocation of at least 128 KB mapped afresh and unmapped at its free. Registered last:
// the setting stays for the rest of the process.
void fresh_pages() { mallopt(M_MMAP_THRESHOLD, 128 * 1024); }
void BM_EigenChunkedFreshPages(benchmark::State& state) {
  fresh_pages();
  run_chunked<eigen_block>(state);
}
void BM_LayersChunkedFreshPages(benchmark::State& state) {
  fresh_pages();
  run_chunked<layers_block>(state);
}

void BM_EigenWhole(benchmark::State& state) {
  const auto p = static_cast<Product>(state.range(0));
  Eigen::setNbThreads(1);
  Operands o;
  for (auto _ : state) {
    if (p == Product::kWeightGradient)
      o.dw.noalias() = o.dy * o.x.transpose();
    else
      eigen_block(o, p, 0, kBatch);
    benchmark::DoNotOptimize(o.out.data());
    benchmark::DoNotOptimize(o.dw.data());
  }
  set_rate(state);
}

#if defined(GOFRESH_BENCH_HAS_CBLAS)
// gofresh's threads run the blocks; OpenBLAS must not start threads of its own.
const bool kOpenBLASOneThread = [] {
  openblas_set_num_threads(1);
  return true;
}();

// Column-major sgemm C (m x n) = op(A) op(B) on raw blocks of the operands.
void sgemm(bool ta, bool tb, Index m, Index n, Index k, const float* a, Index lda, const float* b,
           Index ldb, float* c, Index ldc) {
  cblas_sgemm(CblasColMajor, ta ? CblasTrans : CblasNoTrans, tb ? CblasTrans : CblasNoTrans,
              static_cast<int>(m), static_cast<int>(n), static_cast<int>(k), 1.f, a,
              static_cast<int>(lda), b, static_cast<int>(ldb), 0.f, c, static_cast<int>(ldc));
}

void blas_block(Operands& o, Product p, Index c0, Index n) {
  const Index w = kWidth;
  switch (p) {
    case Product::kForward:
      sgemm(false, false, w, n, w, o.w.data(), w, o.x.data() + c0 * w, w, o.out.data() + c0 * w, w);
      break;
    case Product::kInputGradient:
      sgemm(true, false, w, n, w, o.w.data(), w, o.dy.data() + c0 * w, w, o.out.data() + c0 * w, w);
      break;
    case Product::kWeightGradient:
      sgemm(false, true, w, w, n, o.dy.data() + c0 * w, w, o.x.data() + c0 * w, w,
            o.dw_parts[static_cast<std::size_t>(c0 / kChunk)].data(), w);
      break;
  }
}

void BM_OpenBLASChunked(benchmark::State& state) {
  run_chunked<blas_block>(state);
  // The products called from several threads at once must still be right.
  Operands blas, eigen;
  gofresh::parallel_for(kBatch / kChunk, [&](Index c) {
    for (int p = 0; p < 3; ++p) {
      blas_block(blas, static_cast<Product>(p), c * kChunk, kChunk);
      eigen_block(eigen, static_cast<Product>(p), c * kChunk, kChunk);
    }
  });
  for (std::size_t c = 0; c < blas.dw_parts.size(); ++c)
    if (!blas.dw_parts[c].isApprox(eigen.dw_parts[c], 1e-4f))
      state.SkipWithError("OpenBLAS's products differ from Eigen's");
  if (!blas.out.isApprox(eigen.out, 1e-4f)) state.SkipWithError("OpenBLAS's products differ");
}

void BM_OpenBLASWhole(benchmark::State& state) {
  const auto p = static_cast<Product>(state.range(0));
  Operands o;
  for (auto _ : state) {
    if (p == Product::kWeightGradient)
      sgemm(false, true, kWidth, kWidth, kBatch, o.dy.data(), kWidth, o.x.data(), kWidth,
            o.dw.data(), kWidth);
    else
      blas_block(o, p, 0, kBatch);
    benchmark::DoNotOptimize(o.out.data());
    benchmark::DoNotOptimize(o.dw.data());
  }
  set_rate(state);
}
#endif

// Arguments: product (0 forward, 1 input gradient, 2 weight gradient), threads.
void chunked_args(benchmark::internal::Benchmark* b) {
  b->ArgsProduct({{0, 1, 2}, {1, 2}})->ArgNames({"product", "threads"})->UseRealTime();
}
void whole_args(benchmark::internal::Benchmark* b) {
  b->DenseRange(0, 2)->ArgName("product")->UseRealTime();
}

}  // namespace

BENCHMARK(BM_EigenChunked)->Apply(chunked_args);
BENCHMARK(BM_LayersChunked)->Apply(chunked_args);
BENCHMARK(BM_EigenWhole)->Apply(whole_args);
#if defined(GOFRESH_BENCH_HAS_CBLAS)
BENCHMARK(BM_OpenBLASChunked)->Apply(chunked_args);
BENCHMARK(BM_OpenBLASWhole)->Apply(whole_args);
#endif
BENCHMARK(BM_EigenChunkedFreshPages)->Apply(chunked_args);
BENCHMARK(BM_LayersChunkedFreshPages)->Apply(chunked_args);

BENCHMARK_MAIN();
