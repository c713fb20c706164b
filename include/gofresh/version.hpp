/// @file
/// Library version. CMake reads the three macros below to version the package.
#pragma once

#define GOFRESH_VERSION_MAJOR 0
#define GOFRESH_VERSION_MINOR 1
#define GOFRESH_VERSION_PATCH 0

namespace gofresh {

/// The library version as "MAJOR.MINOR.PATCH".
inline constexpr const char* kVersionString = "0.1.0";

}  // namespace gofresh
