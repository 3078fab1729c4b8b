#pragma once
// Typed exceptions thrown at the edges (I/O, CLI, options). Inner code asserts invariants instead.
// Every message names the file (and line or field) and what was expected, so the CLI can print it as
// one line and exit non-zero.

#include <stdexcept>
#include <string>

namespace lvba {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A file or folder could not be opened, created, written or renamed.
class IoError : public Error {
 public:
  using Error::Error;
};

// A file was read but its content is not what the format says.
class FormatError : public Error {
 public:
  using Error::Error;
};

// An option or argument is out of range or inconsistent.
class OptionError : public Error {
 public:
  using Error::Error;
};

// "path:line: message" (line <= 0 leaves the line out).
std::string WhereInFile(const std::string& path, long line, const std::string& message);

}  // namespace lvba
