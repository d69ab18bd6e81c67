#include "core/tool.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "core/error.h"
#include "core/log.h"

namespace nytr {

std::string version_string() { return "nytr 0.1.0"; }

void add_common_options(CLI::App& app, CommonOptions& o, bool with_set) {
  app.set_version_flag("--version", version_string());
  app.add_flag("-q,--quiet", o.quiet, "No progress or informational messages on stderr");
  app.add_flag("-v,--verbose", o.verbose, "More messages on stderr");
  app.add_option("--threads", o.threads, "Worker threads (0 = all hardware threads)")->check(CLI::NonNegativeNumber);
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    log::error(std::string(e.what()) + " (see " + name + " --help)");
    return int(ExitCode::usage);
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

}  // namespace nytr
