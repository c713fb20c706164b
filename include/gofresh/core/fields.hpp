/// @file
/// Naming the fields of configuration structs in one place: `for_each_field(config, f)` calls
/// f(name, value) for every field, so that whatever is made from a config (a cache key, a
/// record of the settings) can list all of it, and `field_count<T>()` counts an aggregate's
/// fields, so that a test can check that no field was left out of for_each_field.
#pragma once

#include <cstddef>

namespace gofresh {

namespace detail {

// Converts to anything: probes how many initialisers an aggregate takes.
struct AnyField {
  template <class T>
  operator T() const;  // NOLINT(google-explicit-constructor): declared for the probe only
};

template <class T, class... Fields>
constexpr std::size_t count_fields() {
  if constexpr (requires { T{Fields{}..., AnyField{}}; })
    return count_fields<T, Fields..., AnyField>();
  else
    return sizeof...(Fields);
}

}  // namespace detail

/// The number of fields of the aggregate T (for flat structs of scalars, enums and strings,
/// as the library's config structs are).
template <class T>
[[nodiscard]] constexpr std::size_t field_count() {
  return detail::count_fields<T>();
}

/// The number of fields for_each_field(T) names.
template <class T>
[[nodiscard]] constexpr std::size_t named_field_count() {
  std::size_t n = 0;
  for_each_field(T{}, [&n](const char*, const auto&) { ++n; });
  return n;
}

}  // namespace gofresh
