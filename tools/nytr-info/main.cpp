// nytr-info FILE... — prints what nytr intermediate files hold (stdout).
#include <CLI/CLI.hpp>
#include <iostream>

#include "core/tool.h"
#include "info_lib.h"

int main(int argc, char** argv) {
  CLI::App app{"Prints what a nytr intermediate file holds: version, counts, bounds, names, provenance.", "nytr-info"};
  nytr::CommonOptions common;
  nytr::add_common_options(app, common, /*with_set=*/false);
  std::vector<std::string> files;
  nytr::info::InfoOptions options;
  app.add_option("FILE", files, "Files to describe (.nyg, .nyh, .exr)")->required();
  app.add_flag("-s,--sections", options.sections,
               "Also list each file's internal sections (and a heightmap's full CRS WKT)");
  return nytr::run_tool("nytr-info", app, argc, argv, common, [&] {
    for (const std::string& f : files) nytr::info::print_info(f, std::cout, options);
    std::cout.flush();
    return 0;
  });
}
