/// @file
/// Rng engine states in gofresh archives (a checkpoint resumes its random streams exactly).
#pragma once

#include <cstdint>
#include <string_view>

#include "gofresh/core/archive.hpp"
#include "gofresh/core/random.hpp"

namespace gofresh {

/// Appends the engine state of `rng`.
inline void write_rng(ByteWriter& out, const Rng& rng) {
  for (const auto word : rng.state()) out.write(word);
}

/// Reads an engine state written by write_rng.
/// @throws IoError naming `field` for a truncated or all-zero state.
[[nodiscard]] inline Rng read_rng(ByteReader& in, std::string_view field) {
  Rng::state_type s;
  for (auto& word : s) word = in.read<std::uint64_t>(field);
  if (s == Rng::state_type{}) in.fail(field, "all-zero engine state");
  Rng rng;
  rng.set_state(s);
  return rng;
}

}  // namespace gofresh
