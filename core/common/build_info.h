#pragma once
/// Facts about this build that differ between checkouts. They live in one generated source file
/// (build_info.cpp.in) instead of compile definitions, so that every other translation unit
/// compiles identically in any clone and ccache hits across checkouts and CI clones.
#include <string>

namespace rasor {

/// Root of the source tree this binary was built from (resources/, scenes/).
const std::string& sourceDir();

}  // namespace rasor
