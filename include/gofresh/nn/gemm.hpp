/// @file
/// Matrix products for the layers: Eigen's own GEMM kernel, with its packing buffers kept per
/// thread instead of allocated by every product.
///
/// Eigen allocates two packing buffers for each large product (256 KB each for the 256-wide
/// layers) and frees them at its end. When such sizes come and go at the top of the heap,
/// glibc's malloc gives the memory back to the kernel after each product and takes it again at
/// the next, and every page of it faults and is zeroed anew: in a plain program running SAC
/// updates at batch 2048 that made updates 2x slower (550 k page faults in 60 updates; whether
/// it happens depends on what else the program allocates). Here the buffers live as long as
/// the thread and only grow; the blocking sizes, the kernel and so the results are Eigen's, to
/// the bit.
#pragma once

#include <cstddef>
#include <new>
#include <type_traits>

#include <Eigen/Core>

#include "gofresh/core/types.hpp"

namespace gofresh::nn {

namespace detail {

// Two aligned buffers that only grow: Eigen's packed lhs and rhs blocks.
template <class S>
class GemmWorkspace {
 public:
  GemmWorkspace() = default;
  GemmWorkspace(const GemmWorkspace&) = delete;
  GemmWorkspace& operator=(const GemmWorkspace&) = delete;
  ~GemmWorkspace() {
    for (auto& b : buffers_) release(b);
  }

  /// Buffer `which` (0 or 1) with room for at least `size` scalars.
  S* buffer(int which, std::size_t size) {
    Buffer& b = buffers_[which];
    if (b.size < size) {
      release(b);
      b.data = static_cast<S*>(::operator new(size * sizeof(S), kAlignment));
      b.size = size;
    }
    return b.data;
  }

 private:
  // At least Eigen's largest packet alignment (64 bytes for AVX-512).
  static constexpr std::align_val_t kAlignment{64};
  struct Buffer {
    S* data = nullptr;
    std::size_t size = 0;
  };
  static void release(Buffer& b) noexcept {
    if (b.data != nullptr) ::operator delete(b.data, kAlignment);
    b = {};
  }
  Buffer buffers_[2];
};

template <class S>
GemmWorkspace<S>& gemm_workspace() {
  thread_local GemmWorkspace<S> workspace;
  return workspace;
}

// Eigen's blocking of a sequential product into `rows x cols` over `depth` (what
// gemm_blocking_space computes for a column-major destination), on this thread's buffers.
template <class S>
class WorkspaceBlocking : public Eigen::internal::level3_blocking<S, S> {
 public:
  WorkspaceBlocking(Index rows, Index cols, Index depth) {
    this->m_mc = rows;
    this->m_nc = cols;
    this->m_kc = depth;
    Eigen::internal::computeProductBlockingSizes<S, S, 1>(this->m_kc, this->m_mc, this->m_nc,
                                                          Index{1});
    auto& ws = gemm_workspace<S>();
    this->m_blockA = ws.buffer(0, static_cast<std::size_t>(this->m_mc * this->m_kc));
    this->m_blockB = ws.buffer(1, static_cast<std::size_t>(this->m_kc * this->m_nc));
  }
};

// Whether Eigen evaluates dst = lhs * rhs by its GEMM kernel: not for products small enough
// for its coefficient-based path, nor for a destination that is a row or a column (GEMV).
template <class Dst, class Lhs, class Rhs>
bool uses_gemm_kernel(const Dst& dst, const Lhs& lhs, const Rhs& rhs) {
  return rhs.rows() + dst.rows() + dst.cols() >= EIGEN_GEMM_TO_COEFFBASED_THRESHOLD &&
         lhs.cols() > 0 && dst.rows() > 1 && dst.cols() > 1;
}

// dst += lhs * rhs by Eigen's sequential GEMM on this thread's buffers.
template <class Dst, class Lhs, class Rhs>
void gemm_kernel_add(Dst& dst, const Lhs& a_lhs, const Rhs& a_rhs) {
  namespace ei = Eigen::internal;
  using S = typename std::remove_cvref_t<Dst>::Scalar;
  using LhsTraits = ei::blas_traits<Lhs>;
  using RhsTraits = ei::blas_traits<Rhs>;
  static_assert(!LhsTraits::NeedToConjugate && !RhsTraits::NeedToConjugate,
                "gemm: real products only");
  static_assert(!(std::remove_cvref_t<Dst>::Flags & Eigen::RowMajorBit),
                "gemm: column-major destinations only");
  const auto& lhs = LhsTraits::extract(a_lhs);
  const auto& rhs = RhsTraits::extract(a_rhs);
  using L = std::remove_cvref_t<decltype(lhs)>;
  using R = std::remove_cvref_t<decltype(rhs)>;
  constexpr int kLhsOrder = (L::Flags & Eigen::RowMajorBit) ? Eigen::RowMajor : Eigen::ColMajor;
  constexpr int kRhsOrder = (R::Flags & Eigen::RowMajorBit) ? Eigen::RowMajor : Eigen::ColMajor;
  const S alpha = ei::blas_traits<Lhs>::extractScalarFactor(a_lhs) *
                  ei::blas_traits<Rhs>::extractScalarFactor(a_rhs);
  WorkspaceBlocking<S> blocking(dst.rows(), dst.cols(), a_lhs.cols());
  ei::general_matrix_matrix_product<
      Index, S, kLhsOrder, false, S, kRhsOrder, false, Eigen::ColMajor,
      std::remove_cvref_t<Dst>::InnerStrideAtCompileTime>::run(dst.rows(), dst.cols(), a_lhs.cols(),
                                                               &lhs.coeffRef(0, 0),
                                                               lhs.outerStride(),
                                                               &rhs.coeffRef(0, 0),
                                                               rhs.outerStride(),
                                                               &dst.coeffRef(0, 0),
                                                               dst.innerStride(), dst.outerStride(),
                                                               alpha, blocking, nullptr);
}

}  // namespace detail

/// dst += lhs * rhs for column-major blocks (or transposes of them) of real matrices, with
/// the result of `dst.noalias() += lhs * rhs` to the bit and no allocation once the thread's
/// buffers have grown to the product's size. `dst` must not alias the operands.
template <class Dst, class Lhs, class Rhs>
void gemm_add(Dst&& dst, const Lhs& lhs, const Rhs& rhs) {
  if (detail::uses_gemm_kernel(dst, lhs, rhs))
    detail::gemm_kernel_add(dst, lhs, rhs);
  else
    dst.noalias() += lhs * rhs;
}

/// dst = lhs * rhs, as `dst.noalias() = lhs * rhs` (see gemm_add); `dst` has the product's size.
template <class Dst, class Lhs, class Rhs>
void gemm_assign(Dst&& dst, const Lhs& lhs, const Rhs& rhs) {
  if (detail::uses_gemm_kernel(dst, lhs, rhs)) {
    dst.setZero();
    detail::gemm_kernel_add(dst, lhs, rhs);
  } else {
    dst.noalias() = lhs * rhs;
  }
}

}  // namespace gofresh::nn
