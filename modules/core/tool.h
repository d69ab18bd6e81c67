// core/tool.h — what every nytr executable shares: the common options of DESIGN.md §7 and the
// error-to-exit-code translation of a tool's main().
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace nytr {

struct CommonOptions {
  bool quiet = false;
  bool verbose = false;
  int threads = 0;                // 0 = all hardware threads
  std::vector<std::string> sets;  // --set key=value, in command-line order
};

// Adds --version, -q/--quiet, -v/--verbose, --threads N and (when `with_set`) --set key=value.
void add_common_options(CLI::App& app, CommonOptions& options, bool with_set = true);
// Applies -q/-v to the log level; call after parsing.
void apply_common_options(const CommonOptions& options);

// Runs a tool's main: parses argv with `app` (help and --version exit 0, a bad command line exits 2
// with CLI11's message), applies `options`, then runs `body`, turning nytr::Error into
// "tool: error: message" with its exit code and any other exception into exit 1.
int run_tool(const std::string& name, CLI::App& app, int argc, char** argv, const CommonOptions& options,
             const std::function<int()>& body);

std::string version_string();

}  // namespace nytr
