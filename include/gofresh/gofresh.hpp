/// @file
/// Umbrella header: the whole library except the MuJoCo environments.
#pragma once

#include "gofresh/version.hpp"

#include "gofresh/core/archive.hpp"
#include "gofresh/core/checksum.hpp"
#include "gofresh/core/config.hpp"
#include "gofresh/core/parallel.hpp"
#include "gofresh/core/random.hpp"
#include "gofresh/core/types.hpp"

#include "gofresh/nn/activations.hpp"
#include "gofresh/nn/adam.hpp"
#include "gofresh/nn/batch_norm.hpp"
#include "gofresh/nn/concepts.hpp"
#include "gofresh/nn/linear.hpp"
#include "gofresh/nn/mlp.hpp"
#include "gofresh/nn/parameter.hpp"
#include "gofresh/nn/serialization.hpp"
