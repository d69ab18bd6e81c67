// --points: scattered elevation points (e.g. LiDAR ground returns) -> CGAL 2D Delaunay
// triangulation in the xy plane -> linear interpolation at the grid samples. Samples outside the
// convex hull of the points are no-data. The only file of nytr-heightmap that includes CGAL.
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Projection_traits_xy_3.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "core/error.h"
#include "core/file.h"
#include "heightmap_tool.h"

namespace nytr::tools {
namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Traits = CGAL::Projection_traits_xy_3<Kernel>;
using Delaunay = CGAL::Delaunay_triangulation_2<Traits>;
using Point = Kernel::Point_3;
}  // namespace

heightmap::HeightmapData rasterise_points(const std::string& path, double spacing, const ProgressFn& progress) {
  check_input_file(path);  // a regular file: a FIFO or /dev/zero would block or never end
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the point file");
  std::vector<Point> points;
  std::string line;
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (uint64_t number = 1; std::getline(in, line); ++number) {
    for (char& c : line)
      if (c == ',' || c == ';' || c == '\t' || c == '\r') c = ' ';
    const char* p = line.c_str();
    while (*p == ' ') ++p;
    if (*p == 0 || *p == '#') continue;
    double v[3];
    for (int k = 0; k < 3; ++k) {
      char* end = nullptr;
      errno = 0;
      v[k] = std::strtod(p, &end);
      if (end == p || errno == ERANGE || !std::isfinite(v[k]))
        throw InputError(path, "line " + std::to_string(number), "expected three finite numbers 'x y z'");
      p = end;
    }
    if (std::fabs(v[2]) > heightmap::kMaxAbsHeight)
      throw InputError(path, "line " + std::to_string(number),
                       "height " + std::to_string(v[2]) + " is beyond the ±" +
                           std::to_string(heightmap::kMaxAbsHeight) + " m a .nyh holds");
    points.emplace_back(v[0], v[1], v[2]);
    for (int k = 0; k < 2; ++k) {
      lo[k] = std::min(lo[k], v[k]);
      hi[k] = std::max(hi[k], v[k]);
    }
  }
  if (points.size() < 3)
    throw InputError(path, "", "at least 3 points are needed, found " + std::to_string(points.size()));
  const double nx = std::floor((hi[0] - lo[0]) / spacing) + 1, ny = std::floor((hi[1] - lo[1]) / spacing) + 1;
  if (nx < 2 || ny < 2)
    throw InputError(path, "", "the points span less than one --spacing (" + std::to_string(spacing) + " m) in x or y");
  if (nx > heightmap::kMaxSide || ny > heightmap::kMaxSide || nx * ny > double(heightmap::kMaxSamples))
    throw InputError(path, "",
                     "a grid of " + std::to_string(uint64_t(nx)) + " x " + std::to_string(uint64_t(ny)) +
                         " samples at --spacing " + std::to_string(spacing) + " is larger than a .nyh holds");
  Delaunay dt(points.begin(), points.end());
  if (dt.dimension() < 2) throw InputError(path, "", "the points are collinear: no surface to triangulate");
  if (progress) progress(0.3, "triangulated");

  heightmap::HeightmapData d;
  d.width = uint32_t(nx);
  d.height = uint32_t(ny);
  const uint64_t w = d.width;
  d.heights.assign(w * d.height, NAN);
  Delaunay::Face_handle hint;
  for (uint32_t y = 0; y < d.height; ++y) {
    for (uint32_t x = 0; x < d.width; ++x) {
      const double px = lo[0] + x * spacing, py = lo[1] + y * spacing;
      Delaunay::Locate_type type;
      int li;
      Delaunay::Face_handle f = dt.locate(Point(px, py, 0), type, li, hint);
      if (type == Delaunay::OUTSIDE_CONVEX_HULL || type == Delaunay::OUTSIDE_AFFINE_HULL || dt.is_infinite(f)) continue;
      hint = f;
      const Point &a = f->vertex(0)->point(), &b = f->vertex(1)->point(), &c = f->vertex(2)->point();
      // Barycentric interpolation in the xy projection.
      const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
      if (det == 0) continue;
      const double l1 = ((px - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (py - a.y())) / det;
      const double l2 = ((b.x() - a.x()) * (py - a.y()) - (px - a.x()) * (b.y() - a.y())) / det;
      d.heights[uint64_t(y) * w + x] = float((1 - l1 - l2) * a.z() + l1 * b.z() + l2 * c.z());
    }
    if (progress && y % 64 == 0 && !progress(0.3 + 0.7 * y / double(d.height), "rasterising"))
      throw RuntimeError("cancelled");
  }
  d.nodata.assign(heightmap::mask_bytes(w * d.height), 0);
  uint64_t holes = 0;
  for (uint64_t i = 0; i < d.heights.size(); ++i)
    if (std::isnan(d.heights[i])) {
      heightmap::set_nodata(d.nodata, i);
      ++holes;
    }
  if (holes == 0) d.nodata.clear();
  d.geo.origin_x = lo[0];
  d.geo.origin_y = lo[1];
  d.geo.step_x = d.geo.step_y = d.geo.spacing_x_m = d.geo.spacing_y_m = spacing;
  d.geo.pixel_is_point = true;
  return d;
}

}  // namespace nytr::tools
