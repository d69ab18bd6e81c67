// nytr-render --geotiff: a top-down orthographic render of a georeferenced heightmap written as a
// GeoTIFF with the heightmap's CRS, so it lays over the source DEM in a GIS (written by GDAL in the
// image plugin, imageio.h).
#pragma once

#include <array>
#include <string>

namespace nytr::world {
struct World;
}
namespace nytr::film {
struct ExrImage;
}

namespace nytr::tools {

struct GeoTiffPlan {
  // GDAL's geotransform: CRS x = gt[0] + col gt[1] + row gt[2], y = gt[3] + col gt[4] + row gt[5],
  // (col, row) = (0, 0) the top-left corner of the top-left pixel. North up: gt[2] = gt[4] = 0.
  std::array<double, 6> geotransform{};
  std::string crs_wkt, heightmap;
};

// Checks that the world's camera is an orthographic view straight down onto its one heightmap,
// with the heightmap's north up in the image and east to the right, and that the heightmap has a
// CRS; returns the geotransform of the film's pixels. Throws UsageError (exit 2) naming what is
// wrong otherwise.
GeoTiffPlan plan_geotiff(const world::World& world);

// Writes the beauty of `image` as sRGB 8-bit RGB plus alpha (the coverage channel A) with the
// plan's geotransform and CRS, through AtomicOutput. Throws OutputError when it cannot.
void write_geotiff(const std::string& path, const film::ExrImage& image, const GeoTiffPlan& plan);

}  // namespace nytr::tools
