#pragma once
/// Base64 (RFC 4648, with padding) for binary payloads inside JSON files, e.g. a library
/// classifier's model bytes in a selector file.
#include <optional>
#include <string>

namespace rasor {

std::string base64Encode(const std::string& bytes);
/// The decoded bytes, or nothing when `text` is not canonical padded base64 (wrong length, a
/// character outside the alphabet, misplaced padding): callers report their own file and key.
std::optional<std::string> base64Decode(const std::string& text);

}  // namespace rasor
