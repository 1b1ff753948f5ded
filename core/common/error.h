#pragma once
/// RASOR's error hierarchy. Every failure that reaches a user names the file (or source) and the
/// field or key that is wrong, so the one line printed by the CLI or shown by the GUI is enough
/// to fix the input.
#include <stdexcept>
#include <string>

namespace rasor {

/// Base of all RASOR errors. `what()` is the complete, user-facing one-line message.
class Error : public std::runtime_error {
 public:
  /// @param source file path, scene, or other origin of the problem ("" if none)
  /// @param field  the offending field, key or stage ("" if none)
  /// @param problem what is wrong, phrased for a user
  Error(std::string source, std::string field, std::string problem);

  const std::string& source() const { return source_; }
  const std::string& field() const { return field_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string source_, field_, problem_;
};

/// A file is missing, unreadable or cannot be written.
class IoError : public Error {
 public:
  using Error::Error;
};

/// A file exists but its content is malformed: truncated, lying header, bad JSON, wrong types.
class FormatError : public Error {
 public:
  using Error::Error;
};

/// A parameter key is unknown, a value has the wrong type or is out of range.
class ParameterError : public Error {
 public:
  using Error::Error;
};

/// An algorithm cannot run on the given input (e.g. unknown algorithm name).
class AlgorithmError : public Error {
 public:
  using Error::Error;
};

/// A frame source (sensor, replay) failed: no device, device lost.
class SensorError : public Error {
 public:
  using Error::Error;
};

/// Long work was cancelled through a ProgressSink.
class CancelledError : public Error {
 public:
  explicit CancelledError(std::string what = "cancelled") : Error("", "", std::move(what)) {}
};

}  // namespace rasor
