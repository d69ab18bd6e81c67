// nytr-info FILE... — prints what nytr intermediate files hold (stdout).
#include <CLI/CLI.hpp>
#include <iostream>

#include "core/tool.h"
#include "info_tool.h"

int main(int argc, char** argv) {
  CLI::App app{"Prints what a nytr intermediate file holds: version, counts, bounds, names, provenance.", "nytr-info"};
  nytr::CommonOptions common;
  nytr::add_common_options(app, common, /*with_set=*/false);
  nytr::tools::InfoCommand cmd;
  app.add_option("FILE", cmd.files, "Files to describe (.nyg, .nyh, .exr)")->required();
  app.add_flag("-s,--sections", cmd.sections,
               "Also list each file's internal sections (and a heightmap's full CRS WKT)");
  return nytr::run_tool("nytr-info", app, argc, argv, common, [&] { return nytr::tools::run_info(cmd, std::cout); });
}
