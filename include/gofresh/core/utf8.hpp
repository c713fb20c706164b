/// @file
/// UTF-8 validation, for text that ends up in JSON files (which must be UTF-8).
#pragma once

#include <cstddef>
#include <string_view>

namespace gofresh {

/// The offset of the first byte of `text` that is not part of a well-formed UTF-8 sequence, or
/// npos when the whole text is valid UTF-8.
[[nodiscard]] inline std::size_t invalid_utf8_at(std::string_view text) noexcept {
  std::size_t i = 0;
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    const std::size_t n = c < 0x80         ? 1
                          : (c >> 5) == 6  ? 2
                          : (c >> 4) == 14 ? 3
                          : (c >> 3) == 30 ? 4
                                           : 0;
    if (n == 0 || i + n > text.size()) return i;
    for (std::size_t k = 1; k < n; ++k)
      if ((static_cast<unsigned char>(text[i + k]) >> 6) != 2) return i;
    i += n;
  }
  return std::string_view::npos;
}

}  // namespace gofresh
