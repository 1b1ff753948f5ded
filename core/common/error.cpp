#include "core/common/error.h"

namespace rasor {
namespace {
/// Control characters written as escapes: a key or value quoted from a file may hold a newline,
/// and every error must stay one line (a log keeps one line per failure).
std::string oneLine(const std::string& text) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c != 0x7f) {
      out += ch;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

std::string compose(const std::string& source, const std::string& field, const std::string& problem) {
  std::string msg;
  if (!source.empty()) msg += source + ": ";
  if (!field.empty()) msg += field + ": ";
  msg += problem;
  return oneLine(msg);
}
}  // namespace

Error::Error(std::string source, std::string field, std::string problem)
    : std::runtime_error(compose(source, field, problem)),
      source_(std::move(source)),
      field_(std::move(field)),
      problem_(std::move(problem)) {}

}  // namespace rasor
