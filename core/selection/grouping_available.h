#pragma once
/// Whether the learned grouping (core/grouping) is part of this tree: auto and the protocol use
/// its model's agreement and its segmentation when it is.
#if __has_include("core/grouping/grouping.h")
#define RASOR_HAVE_GROUPING 1
#include "core/grouping/grouping.h"
#else
#define RASOR_HAVE_GROUPING 0
#endif
