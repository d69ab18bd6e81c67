// nytr-heightmap INPUT -o OUT.nyh — builds a .nyh height grid from a DEM, an image or points.
#include <CLI/CLI.hpp>

#include "core/error.h"
#include "core/progress.h"
#include "core/tool.h"
#include "heightmap_lib.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Builds a .nyh height grid from a DEM (GeoTIFF, SRTM .hgt, any GDAL raster), an image or EXR "
      "(OpenImageIO), or scattered x y z points (Delaunay triangulation, rasterised).",
      "nytr-heightmap"};
  nytr::CommonOptions common;
  nytr::add_common_options(app, common, /*with_set=*/false);
  std::string input, output;
  nytr::heightmap_tool::HeightmapOptions o;
  double nodata = 0, scale = 0;
  app.add_option("INPUT", input, "Raster to import (any GDAL raster; .exr/.png/.jpg/.hdr/... through OpenImageIO)");
  app.add_option("-o,--output", output, "Height grid to write (.nyh)")->required();
  auto* nd =
      app.add_option("--nodata", nodata, "Height value that marks missing samples (default: the file's no-data value)")
          ->type_name("V");
  app.add_option("--exaggeration", o.exaggeration, "Vertical exaggeration K (> 0)")
      ->type_name("K")
      ->capture_default_str();
  auto* sc =
      app.add_option("--scale", scale, "Metres per pixel for inputs without georeference (default 1)")->type_name("M");
  app.add_option("--points", o.points, "Scattered points, one 'x y z' per line (metres), instead of INPUT")
      ->type_name("FILE");
  app.add_option(
         "--crs", o.crs,
         "CRS of the --points coordinates: EPSG:code, WKT or a PROJ string (projected, metres); kept in the .nyh")
      ->type_name("CRS");
  app.add_option("--spacing", o.spacing, "Grid spacing in metres for --points")->type_name("M");
  app.add_option("--tile-level", o.tile_level, "Tiles of 2^L x 2^L cells for the intersector")
      ->type_name("L")
      ->capture_default_str();
  return nytr::run_tool("nytr-heightmap", app, argc, argv, common, [&] {
    if (input.empty() == o.points.empty()) throw nytr::UsageError("give either INPUT or --points FILE");
    if (nd->count()) o.nodata = nodata;
    if (sc->count()) o.scale = scale;
    nytr::TerminalProgress progress("nytr-heightmap");
    nytr::heightmap_tool::build_heightmap(input, output, o, progress.fn());
    progress.finish();
    return 0;
  });
}
