// nytr-heightmap as a library: a DEM (any raster GDAL reads: GeoTIFF, SRTM .hgt, ASCII grids, ...),
// a plain image or EXR through OpenImageIO, or scattered points (CGAL Delaunay, rasterised) in; a
// .nyh height grid out (formats/heightmap/SPEC.md). main.cpp only parses and calls run_heightmap().
//
// Georeference: spacing converted to metres (projected CRS: by its linear unit; geographic CRS: on
// its ellipsoid at the grid's centre latitude, so the east-west spacing shrinks with cos(latitude));
// rows stored south to north; origin, steps and CRS WKT kept; the raster's AREA_OR_POINT recorded.
// Heights go through the band's scale/offset, feet become metres. No-data: --nodata V, else the
// band's no-data value, and NaN always.
#pragma once

#include <optional>
#include <string>

#include "core/progress.h"
#include "heightmap/nyh.h"

namespace nytr::tools {

struct HeightmapOptions {
  std::optional<double> nodata;  // overrides the file's no-data value
  double exaggeration = 1.0;     // vertical exaggeration, > 0
  std::optional<double> scale;   // metres per pixel for inputs without georeference (default 1)
  std::string points;            // scattered x y z points (metres) instead of a raster
  double spacing = 0.0;          // grid spacing in metres for --points (> 0)
  std::string crs;               // --points: their CRS (EPSG:code, WKT, PROJ string; projected, in metres)
  uint32_t tile_level = heightmap::kDefaultTileLevel;
};

// Reads the input: `input` is a raster unless options.points is set (then `input` is ignored).
// Extensions exr, png, jpg/jpeg, hdr, pfm, tga, bmp, pgm/ppm/pnm go through OpenImageIO, everything
// else through GDAL. Throws InputError (exit 3) for unreadable or corrupt input, rotated
// geotransforms, zero or negative pixel sizes, grids smaller than 2 x 2 or larger than the format's
// limits, and inputs without a single valid sample; UsageError (exit 2) for bad option values.
heightmap::HeightmapData import_heightmap(const std::string& input, const HeightmapOptions& options,
                                          const ProgressFn& progress = {});

// The command line: the input raster (empty with `points`), the .nyh to write and the options.
struct HeightmapCommand : HeightmapOptions {
  std::string input, output;
};

// import_heightmap + write_heightmap (through AtomicOutput: nothing under `output` on failure);
// returns the exit code (errors are thrown).
int run_heightmap(const HeightmapCommand& cmd, const ProgressFn& progress = {});

// Metres per unit step of latitude and longitude at `lat_rad` on an ellipsoid (semi-major axis a,
// inverse flattening inv_f; 0 = sphere): {M(φ), N(φ) cos φ} in metres per radian.
struct MetresPerRadian {
  double north, east;
};
MetresPerRadian metres_per_radian(double lat_rad, double a, double inv_f);

// The WKT 2 of a CRS given as anything GDAL's SetFromUserInput takes (EPSG:32633, WKT, a PROJ
// string) for points in metres: UsageError (exit 2) when it cannot be read, is geographic, or its
// linear unit is not the metre.
std::string points_crs_wkt(const std::string& user_input);

// The point-cloud path (points.cpp, the only file that includes CGAL).
heightmap::HeightmapData rasterise_points(const std::string& path, double spacing, const ProgressFn& progress);

}  // namespace nytr::tools
