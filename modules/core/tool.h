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
  int threads = 0;                // 0 = all hardware threads, at most kMaxThreads
  std::vector<std::string> sets;  // --set key=value, in command-line order
};

// Largest --threads accepted (a usage error above: TBB's arena fails far beyond the core count).
inline constexpr int kMaxThreads = 1024;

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

// Parses an image size "WxH" (decimal digits only, no sign, no space) with 1 <= W, H <= max_edge;
// throws UsageError naming `flag` otherwise. No overflow: "4294967328x32" is refused, not wrapped.
void parse_size_option(const std::string& text, const std::string& flag, int max_edge, int* width, int* height);
// Parses `n` comma-separated finite floats ("X,Y,Z"); throws UsageError naming `flag` otherwise
// (an empty field, trailing text, a value outside float's range such as 1e39, inf or nan).
std::vector<float> parse_float_list(const std::string& text, const std::string& flag, size_t n);

}  // namespace nytr
