// core/error.h — user-facing errors (two tiers, as in pbrt-v4's util/error.h and util/check.h).
//
// User errors are typed exceptions that carry a location (file plus line, JSON path or byte offset)
// and map onto the exit codes of the command-line contract (DESIGN.md §7). They are caught only in a
// tool's main() or a polatsk worker. Programming errors use NYTR_CHECK (check.h) instead.
#pragma once

#include <stdexcept>
#include <string>

namespace nytr {

// Exit codes shared by every tool (DESIGN.md §7).
enum class ExitCode : int {
  ok = 0,
  runtime = 1,    // runtime failure
  usage = 2,      // bad command line
  bad_input = 3,  // bad or missing input
  output = 4,     // output cannot be written
};

class Error : public std::runtime_error {
 public:
  Error(ExitCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ExitCode code() const { return code_; }

 private:
  ExitCode code_;
};

// "file:where: message"; `where` may be empty (the whole file), a line ("12"), a JSON path
// ("/objects/0/transform") or a byte offset ("byte 4096").
std::string format_location(const std::string& file, const std::string& where, const std::string& message);

// Bad or missing input (exit 3).
class InputError : public Error {
 public:
  InputError(const std::string& file, const std::string& where, const std::string& message)
      : Error(ExitCode::bad_input, format_location(file, where, message)), file_(file), where_(where) {}
  const std::string& file() const { return file_; }
  const std::string& where() const { return where_; }

 private:
  std::string file_, where_;
};

// Bad command line (exit 2).
class UsageError : public Error {
 public:
  explicit UsageError(const std::string& message) : Error(ExitCode::usage, message) {}
};

// Output that cannot be written (exit 4).
class OutputError : public Error {
 public:
  OutputError(const std::string& file, const std::string& message)
      : Error(ExitCode::output, format_location(file, "", message)) {}
};

// Anything else that went wrong at run time (exit 1).
class RuntimeError : public Error {
 public:
  explicit RuntimeError(const std::string& message) : Error(ExitCode::runtime, message) {}
};

}  // namespace nytr
