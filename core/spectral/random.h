#pragma once
/// The spectral code's seeded random source is the shared SplitMix64 (core/common/random.h).
#include "core/common/random.h"

namespace rasor::spectral {
using rasor::deriveSeed;
using rasor::SplitMix;
}  // namespace rasor::spectral
