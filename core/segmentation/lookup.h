#pragma once
/// Looking an algorithm up by a name read from somewhere.
#include <string>

namespace rasor {

class Segmenter;

/// SegmenterRegistry::get(name), but an unknown name is an AlgorithmError naming `source`
/// (a file, a JSON key path or a command-line option) and listing the known algorithms, so
/// "unknown algorithm 'nope'" always says where the name came from.
const Segmenter& segmenterNamedIn(const std::string& name, const std::string& source);

}  // namespace rasor
