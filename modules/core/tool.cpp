#include "core/tool.h"

#include <CLI/CLI.hpp>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "core/error.h"
#include "core/file.h"
#include "core/log.h"

namespace nytr {

std::string version_string() { return "nytr 0.1.0"; }

void add_common_options(CLI::App& app, CommonOptions& o, bool with_set) {
  app.set_version_flag("--version", version_string());
  app.add_flag("-q,--quiet", o.quiet, "No progress or informational messages on stderr");
  app.add_flag("-v,--verbose", o.verbose, "More messages on stderr");
  app.add_option("--threads", o.threads, "Worker threads (0 = all hardware threads)")
      ->check(CLI::Range(0, kMaxThreads));
  if (with_set)
    app.add_option("--set", o.sets, "Override a scene or settings value: key.path=value (repeatable)")
        ->type_name("KEY=VALUE");
}

void apply_common_options(const CommonOptions& o) {
  if (o.quiet)
    log::set_level(log::Level::quiet);
  else if (o.verbose)
    log::set_level(log::Level::verbose);
}

int run_tool(const std::string& name, CLI::App& app, int argc, char** argv, const CommonOptions& options,
             const std::function<int()>& body) {
  log::set_program(name);
  install_signal_cleanup();  // temporaries are removed when SIGINT/SIGTERM/SIGHUP ends the process
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    log::error(std::string(e.what()) + " (see " + name + " --help)");
    return int(ExitCode::usage);
  } catch (const Error& e) {  // an option's own parser (add_option_function) refused its value: as in body()
    log::error(e.what());
    return int(e.code());
  }
  apply_common_options(options);
  try {
    return body();
  } catch (const Error& e) {
    log::error(e.what());
    return int(e.code());
  } catch (const std::bad_alloc&) {
    log::error("out of memory");
    return int(ExitCode::runtime);
  } catch (const std::exception& e) {
    log::error(e.what());
    return int(ExitCode::runtime);
  }
}

namespace {

// Strict decimal digits -> value, refusing overflow beyond `max`; false if not a plain number.
bool parse_edge(const std::string& s, long long max, long long* out) {
  if (s.empty() || s.size() > 18) return false;
  long long v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  if (v < 1 || v > max) return false;
  *out = v;
  return true;
}

}  // namespace

void parse_size_option(const std::string& text, const std::string& flag, int max_edge, int* width, int* height) {
  auto x = text.find_first_of("xX");
  long long w = 0, h = 0;
  if (x == std::string::npos || !parse_edge(text.substr(0, x), max_edge, &w) ||
      !parse_edge(text.substr(x + 1), max_edge, &h))
    throw UsageError(flag + " expects WxH with whole numbers from 1 to " + std::to_string(max_edge) + ", got '" + text +
                     "'");
  *width = int(w);
  *height = int(h);
}

std::vector<float> parse_float_list(const std::string& text, const std::string& flag, size_t n) {
  std::vector<float> out;
  size_t start = 0;
  for (size_t i = 0; i < n; ++i) {
    size_t end = text.find(',', start);
    if ((end == std::string::npos) != (i + 1 == n)) break;
    std::string field = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (field.empty() || std::isspace(static_cast<unsigned char>(field[0]))) break;
    char* stop = nullptr;
    errno = 0;
    double v = std::strtod(field.c_str(), &stop);
    if (*stop != '\0' || errno == ERANGE || !std::isfinite(v) || std::fabs(v) > 3.0e38) break;
    out.push_back(float(v));
    start = end + 1;
  }
  if (out.size() != n)
    throw UsageError(flag + " expects " + std::to_string(n) + " comma-separated finite numbers (|v| <= 3e38), got '" +
                     text + "'");
  return out;
}

}  // namespace nytr
