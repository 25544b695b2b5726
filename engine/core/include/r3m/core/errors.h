#pragma once
/// Typed exceptions thrown by the engine. The CLI and the viewer catch them at
/// their boundary and show the message; every message names what is wrong,
/// where, and what to do about it.
#include <stdexcept>
#include <string>

namespace r3m {

/// Base of every error the engine reports to a user.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The user's input (a file, an option, a config value) cannot be used.
class InputError : public Error {
 public:
  using Error::Error;
};

/// A path that does not exist.
class FileNotFoundError : public InputError {
 public:
  using InputError::InputError;
};

/// A path that exists but is not a regular file (a directory, a device).
class NotAFileError : public InputError {
 public:
  using InputError::InputError;
};

/// A file that exists but cannot be opened, read or written.
class FileAccessError : public InputError {
 public:
  using InputError::InputError;
};

/// A file whose extension names no format the engine reads or writes.
class UnsupportedFormatError : public InputError {
 public:
  using InputError::InputError;
};

/// A file that is not what its format says: garbage, truncated, malformed.
class ParseError : public InputError {
 public:
  using InputError::InputError;
};

/// A defect a lenient read accepts with a warning (LoadOptions::lenient):
/// the message says what and where; each frontend adds how to turn it on.
class RecoverableDefectError : public ParseError {
 public:
  using ParseError::ParseError;
};

/// A mesh without vertices or without faces.
class EmptyMeshError : public InputError {
 public:
  using InputError::InputError;
};

/// NaN or infinite vertex coordinates.
class NonFiniteError : public InputError {
 public:
  using InputError::InputError;
};

/// A face that references a vertex that does not exist.
class IndexRangeError : public InputError {
 public:
  using InputError::InputError;
};

/// A configuration or option value outside its valid range.
class ConfigError : public InputError {
 public:
  using InputError::InputError;
};

/// A mesh whose topology an operation cannot handle.
class TopologyError : public Error {
 public:
  using Error::Error;
};

/// An allocation failed, or a run would not fit in the memory the process
/// has. Not a bug: the message says what to lower.
class OutOfMemoryError : public Error {
 public:
  using Error::Error;
};

/// Model weights that are missing, malformed or of an unsupported kind.
class ModelError : public Error {
 public:
  using Error::Error;
};

}  // namespace r3m
