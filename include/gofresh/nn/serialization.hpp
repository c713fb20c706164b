/// @file
/// Saving and loading a module's parameters and buffers; copying and Polyak-averaging them.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "gofresh/core/archive.hpp"
#include "gofresh/core/config.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/nn/concepts.hpp"

namespace gofresh::nn {

/// Archive kind of a parameter file written by save_parameters().
inline constexpr std::string_view kParametersKind = "gofresh.nn.parameters";
inline constexpr std::uint32_t kParametersVersion = 1;

/// Appends every parameter and buffer of `module` (names, shapes, values) to `out`.
template <Module M>
void write_module(ByteWriter& out, M& module) {
  const auto params = module.parameters();
  const auto buffers = module.buffers();
  out.write<std::uint64_t>(params.size());
  for (const auto& p : params) {
    out.write_string(p.name);
    out.write_matrix(*p.value);
  }
  out.write<std::uint64_t>(buffers.size());
  for (const auto& b : buffers) {
    out.write_string(b.name);
    out.write_matrix(*b.value);
  }
}

/// Reads what write_module() wrote into a module of the same architecture.
/// @throws IoError naming the tensor whose name, count or shape differs.
template <Module M>
void read_module(ByteReader& in, M& module) {
  using S = typename M::scalar_type;
  auto read_all = [&](auto list, std::string_view what) {
    const auto n = in.read<std::uint64_t>(what);
    if (n != list.size()) in.fail(what, cat(n, " tensors, the module has ", list.size()));
    for (auto& item : list) {
      const std::string name = in.read_string(what);
      if (name != item.name)
        in.fail(what, cat("tensor '", name, "' where the module has '", item.name, "'"));
      in.template read_matrix_into<S>(*item.value, name);
    }
  };
  read_all(module.parameters(), "parameters");
  read_all(module.buffers(), "buffers");
}

/// Saves parameters and buffers to `path` (versioned, checksummed, atomic).
template <Module M>
void save_parameters(const std::filesystem::path& path, M& module) {
  ByteWriter out;
  write_module(out, module);
  write_archive(path, kParametersKind, kParametersVersion, out);
}

/// Loads parameters and buffers saved by save_parameters() into `module`. On error the module
/// is left unchanged.
/// @throws IoError naming the file and what is wrong with it.
template <Module M>
void load_parameters(const std::filesystem::path& path, M& module) {
  auto archive = read_archive(path, kParametersKind, kParametersVersion);
  M staged = module;  // read into a copy so a bad file cannot leave the module half-loaded
  read_module(archive.payload, staged);
  archive.payload.expect_end();
  module = std::move(staged);
}

/// Copies every parameter and buffer of `source` into `target` (same architecture).
/// @throws std::invalid_argument if the architectures differ.
template <Module M>
void copy_parameters(M& target, M& source) {
  auto check = [](const auto& t, const auto& s) {
    GOFRESH_EXPECTS(t.size() == s.size(),
                    cat("copy_parameters: ", t.size(), " vs ", s.size(), " tensors"));
    for (std::size_t i = 0; i < t.size(); ++i) {
      GOFRESH_EXPECTS(
          t[i].value->rows() == s[i].value->rows() && t[i].value->cols() == s[i].value->cols(),
          cat("copy_parameters: shape mismatch at '", t[i].name, "'"));
      *t[i].value = *s[i].value;
    }
  };
  check(target.parameters(), source.parameters());
  check(target.buffers(), source.buffers());
}

/// Polyak (soft) update of a target network: theta_t = (1 - tau) theta_t + tau theta_s, over
/// parameters only (buffers are left alone, as PyTorch's usual soft_update does).
/// @throws std::invalid_argument if tau is outside [0, 1] or the architectures differ.
template <Module M>
void polyak_update(M& target, M& source, double tau) {
  using S = typename M::scalar_type;
  GOFRESH_EXPECTS(tau >= 0 && tau <= 1, cat("polyak_update: tau must be in [0, 1], got ", tau));
  const auto t = target.parameters();
  const auto s = source.parameters();
  GOFRESH_EXPECTS(t.size() == s.size(),
                  cat("polyak_update: ", t.size(), " vs ", s.size(), " parameters"));
  const auto a = static_cast<S>(tau);
  for (std::size_t i = 0; i < t.size(); ++i)
    GOFRESH_EXPECTS(
        t[i].value->rows() == s[i].value->rows() && t[i].value->cols() == s[i].value->cols(),
        cat("polyak_update: shape mismatch at '", t[i].name, "'"));
  const auto slices = parameter_slices(t);
  parallel_for(static_cast<Index>(slices.size()), [&](Index k) {
    const ParameterSlice& sl = slices[static_cast<std::size_t>(k)];
    auto target_part = slice_of(*t[sl.index].value, sl);
    target_part = target_part * (S(1) - a) + slice_of(*s[sl.index].value, sl) * a;
  });
}

}  // namespace gofresh::nn
