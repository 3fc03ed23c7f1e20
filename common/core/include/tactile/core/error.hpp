#pragma once
// The error model of the core libraries: exceptions that say what was wrong and where it came from.
// Vendor return codes are converted at the boundary (see tactile/dds), exit codes only in main().
#include <stdexcept>
#include <string>

namespace tactile {

/// Base of every error the project's libraries throw. what() names the bad value and its origin.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad input: a malformed message, file or option value.
class InvalidInput : public Error {
 public:
  using Error::Error;
};

/// A file or device that cannot be opened, read or written.
class IoError : public Error {
 public:
  using Error::Error;
};

}  // namespace tactile
