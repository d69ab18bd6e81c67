// nytr-heightmap INPUT -o OUT.nyh — builds a .nyh height grid from a DEM, an image or points.
#include <CLI/CLI.hpp>

#include "core/progress.h"
#include "core/tool.h"
#include "heightmap_tool.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Builds a .nyh height grid from a DEM (GeoTIFF, SRTM .hgt, any GDAL raster), an image or EXR "
      "(OpenImageIO), or scattered x y z points (Delaunay triangulation, rasterised).",
      "nytr-heightmap"};
  nytr::CommonOptions common;
  nytr::add_common_options(app, common, /*with_set=*/false);
  nytr::tools::HeightmapCommand cmd;
  app.add_option("INPUT", cmd.input, "Raster to import (any GDAL raster; .exr/.png/.jpg/.hdr/... through OpenImageIO)");
  app.add_option("-o,--output", cmd.output, "Height grid to write (.nyh)")->required();
  app.add_option("--nodata", cmd.nodata, "Height value that marks missing samples (default: the file's no-data value)")
      ->type_name("V");
  app.add_option("--exaggeration", cmd.exaggeration, "Vertical exaggeration K (> 0)")
      ->type_name("K")
      ->capture_default_str();
  app.add_option("--scale", cmd.scale, "Metres per pixel for inputs without georeference (default 1)")->type_name("M");
  app.add_option("--points", cmd.points, "Scattered points, one 'x y z' per line (metres), instead of INPUT")
      ->type_name("FILE");
  app.add_option(
         "--crs", cmd.crs,
         "CRS of the --points coordinates: EPSG:code, WKT or a PROJ string (projected, metres); kept in the .nyh")
      ->type_name("CRS");
  app.add_option("--spacing", cmd.spacing, "Grid spacing in metres for --points")->type_name("M");
  app.add_option("--tile-level", cmd.tile_level, "Tiles of 2^L x 2^L cells for the intersector")
      ->type_name("L")
      ->capture_default_str();
  return nytr::run_tool("nytr-heightmap", app, argc, argv, common, [&] {
    nytr::TerminalProgress progress("nytr-heightmap");
    int code = nytr::tools::run_heightmap(cmd, progress.fn());
    progress.finish();
    return code;
  });
}
