// nytr-idiff: parses the command line and calls nytr::tools::run_idiff (idiff_tool.h).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "core/tool.h"
#include "idiff_tool.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Compares two multi-channel OpenEXR images channel by channel: RMSE, mean absolute error,\n"
      "max error and relative MSE of A against the reference B, one line per channel on stdout.",
      "nytr-idiff"};
  nytr::CommonOptions common;
  nytr::add_common_options(app, common, /*with_set=*/false);
  nytr::tools::IdiffCommand cmd;
  app.add_option("A", cmd.a, "Image to check (OpenEXR)")->required();
  app.add_option("B", cmd.b, "Reference image (OpenEXR)")->required();
  app.add_option("--channels", cmd.channels, "Channels to compare, comma-separated (default: all that both have)")
      ->delimiter(',')
      ->type_name("LIST");
  app.add_option("--fail", cmd.fail_rmse, "Exit 1 if any compared channel's RMSE exceeds this")
      ->check(CLI::Validator(
          [](std::string& v) {
            char* end = nullptr;
            double d = std::strtod(v.c_str(), &end);
            bool ok = !v.empty() && *end == '\0' && std::isfinite(d) && d >= 0;
            return ok ? std::string() : "must be a finite number >= 0, got '" + v + "'";
          },
          "RMSE"))
      ->type_name("RMSE");
  app.footer(
      "Exit status: 0 within the --fail threshold (always, without --fail), 1 differs,\n"
      "2 bad command line, 3 missing or unreadable input, different sizes or a missing channel.");
  return nytr::run_tool("nytr-idiff", app, argc, argv, common, [&] { return nytr::tools::run_idiff(cmd, std::cout); });
}
