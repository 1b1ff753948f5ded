#pragma once
/// Small string helpers shared by the file readers and the benchmark tables.
#include <cstddef>
#include <string>

namespace rasor {

/// ASCII lower case (file extensions, names); other bytes unchanged.
std::string lower(std::string s);

/// `v` with exactly `digits` decimals ("%.*f").
std::string fixed(double v, int digits);

/// `s` padded with spaces to `width` (on the left when `right`); longer strings are unchanged.
std::string pad(const std::string& s, std::size_t width, bool right = false);

}  // namespace rasor
