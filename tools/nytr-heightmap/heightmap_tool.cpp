#include "heightmap_tool.h"

#include <OpenImageIO/imageio.h>
#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file.h"
#include "core/log.h"

namespace nytr::tools {
namespace {

using heightmap::HeightmapData;

bool is_image_extension(const std::string& ext) {
  for (const char* e : {"exr", "png", "jpg", "jpeg", "hdr", "pfm", "tga", "bmp", "pgm", "ppm", "pnm"})
    if (ext == e) return true;
  return false;
}

void check_size(const std::string& path, uint64_t w, uint64_t h) {
  if (w < 2 || h < 2)
    throw InputError(path, "",
                     std::to_string(w) + " x " + std::to_string(h) + " samples: a height grid needs at least 2 x 2");
  if (w > heightmap::kMaxSide || h > heightmap::kMaxSide || w * h > heightmap::kMaxSamples)
    throw InputError(path, "",
                     std::to_string(w) + " x " + std::to_string(h) +
                         " samples: larger than a .nyh holds (at most 2^20 per side and 2^31 samples)");
}

// Keeps GDAL quiet on stderr; the last message is put into our own errors.
struct GdalSession {
  GdalSession() {
    static std::once_flag once;
    std::call_once(once, [] { GDALAllRegister(); });
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
  }
  ~GdalSession() { CPLPopErrorHandler(); }
  static std::string last() {
    const char* m = CPLGetLastErrorMsg();
    return m && *m ? std::string(": ") + m : std::string();
  }
};

// Sets the mask bit where the value is NaN or equals the no-data value; returns the count of valid samples.
uint64_t apply_nodata(HeightmapData& d, std::optional<double> nodata) {
  const uint64_t n = d.heights.size();
  d.nodata.assign(heightmap::mask_bytes(n), 0);
  uint64_t valid = 0, holes = 0;
  const float nd = nodata ? float(*nodata) : 0.f;
  const bool nd_nan = nodata && std::isnan(*nodata);
  for (uint64_t i = 0; i < n; ++i) {
    float v = d.heights[i];
    bool hole = !std::isfinite(v) || (nodata && !nd_nan && v == nd);
    if (hole) {
      heightmap::set_nodata(d.nodata, i);
      ++holes;
    } else
      ++valid;
  }
  if (holes == 0) d.nodata.clear();
  return valid;
}

HeightmapData read_gdal(const std::string& path, const HeightmapOptions& o, const ProgressFn& progress,
                        nlohmann::json& settings) {
  GdalSession session;
  std::unique_ptr<GDALDataset> ds(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  if (!ds) throw InputError(path, "", "cannot read as a raster (GDAL)" + GdalSession::last());
  if (ds->GetRasterCount() < 1) throw InputError(path, "", "the raster has no band");
  const uint64_t w = uint64_t(ds->GetRasterXSize()), h = uint64_t(ds->GetRasterYSize());
  check_size(path, w, h);
  settings["input_format"] = std::string("gdal:") + ds->GetDriver()->GetDescription();
  GDALRasterBand* band = ds->GetRasterBand(1);

  HeightmapData d;
  d.width = uint32_t(w);
  d.height = uint32_t(h);
  heightmap::Georeference& g = d.geo;
  double gt[6];
  const bool has_gt = ds->GetGeoTransform(gt) == CE_None;
  const OGRSpatialReference* srs = ds->GetSpatialRef();
  bool flip = true;  // raster row 0 is north unless the geotransform says otherwise
  if (has_gt) {
    if (gt[2] != 0 || gt[4] != 0)
      throw InputError(path, "geotransform", "rotated or sheared rasters are not supported (warp it first: gdalwarp)");
    if (!(gt[1] > 0) || !std::isfinite(gt[1]))
      throw InputError(path, "geotransform", "pixel width " + std::to_string(gt[1]) + " is not positive");
    if (gt[5] == 0 || !std::isfinite(gt[5])) throw InputError(path, "geotransform", "pixel height is zero");
    flip = gt[5] < 0;
    g.step_x = gt[1];
    g.step_y = std::fabs(gt[5]);
    // GDAL reports pixel-corner geotransforms even for pixel-is-point GeoTIFFs, so sample centres
    // are half a pixel in.
    g.origin_x = gt[0] + 0.5 * gt[1];
    g.origin_y = gt[3] + (flip ? (double(h) - 0.5) : 0.5) * gt[5];
    if (o.scale) log::warn("--scale ignored: " + path + " is georeferenced");
  } else {
    double s = o.scale.value_or(1.0);
    g.step_x = g.step_y = s;
    g.origin_x = g.origin_y = 0;
  }
  g.spacing_x_m = g.step_x;
  g.spacing_y_m = g.step_y;
  if (srs && has_gt) {
    char* wkt = nullptr;
    const char* opts[] = {"FORMAT=WKT2_2018", "MULTILINE=NO", nullptr};
    if (srs->exportToWkt(&wkt, opts) == OGRERR_NONE && wkt) g.crs_wkt = wkt;
    CPLFree(wkt);
    if (srs->IsGeographic()) {
      g.geographic = true;
      const double to_rad = srs->GetAngularUnits(nullptr);
      const double lat = (g.origin_y + 0.5 * double(h - 1) * g.step_y) * to_rad;
      if (!(std::fabs(lat) < 0.5 * M_PI)) throw InputError(path, "geotransform", "latitudes outside (-90, 90) degrees");
      OGRErr err = OGRERR_NONE;
      const double a = srs->GetSemiMajor(&err), inv_f = srs->GetInvFlattening(&err);
      MetresPerRadian m = metres_per_radian(lat, a, inv_f);
      g.spacing_x_m = g.step_x * to_rad * m.east;
      g.spacing_y_m = g.step_y * to_rad * m.north;
    } else {
      const double unit = srs->GetLinearUnits();
      if (unit > 0) {
        g.spacing_x_m *= unit;
        g.spacing_y_m *= unit;
      }
    }
  }
  const char* aop = ds->GetMetadataItem("AREA_OR_POINT");
  g.pixel_is_point = aop && EQUAL(aop, "Point");

  int has_nd = 0;
  double file_nd = band->GetNoDataValue(&has_nd);
  std::optional<double> nodata = o.nodata;
  if (!nodata && has_nd) nodata = file_nd;
  int has_scale = 0, has_offset = 0;
  double vscale = band->GetScale(&has_scale), voffset = band->GetOffset(&has_offset);
  if (!has_scale) vscale = 1;
  if (!has_offset) voffset = 0;
  std::string unit = band->GetUnitType() ? band->GetUnitType() : "";
  double to_metres = 1;
  if (unit == "ft" || unit == "foot" || unit == "feet")
    to_metres = 0.3048;
  else if (unit == "US survey foot" || unit == "ftUS")
    to_metres = 1200.0 / 3937.0;

  d.heights.resize(w * h);
  std::vector<float> row(w);
  for (uint64_t r = 0; r < h; ++r) {
    if (band->RasterIO(GF_Read, 0, int(r), int(w), 1, row.data(), int(w), 1, GDT_Float32, 0, 0) != CE_None)
      throw InputError(path, "row " + std::to_string(r), "cannot read the raster" + GdalSession::last());
    float* out = d.heights.data() + (flip ? h - 1 - r : r) * w;
    for (uint64_t x = 0; x < w; ++x) {
      float v = row[x];
      // No-data is compared on the stored value, before scale/offset (GDAL's convention).
      if (nodata && !std::isnan(*nodata) && v == float(*nodata)) v = NAN;
      out[x] = std::isnan(v) ? NAN : float((double(v) * vscale + voffset) * to_metres);
    }
    if (progress && r % 64 == 0 && !progress(0.8 * double(r) / double(h), "reading")) throw RuntimeError("cancelled");
  }
  if (nodata) settings["nodata"] = std::isnan(*nodata) ? nlohmann::json("nan") : nlohmann::json(*nodata);
  if (apply_nodata(d, std::nullopt) == 0) throw InputError(path, "", "every sample is no-data: nothing to ray-trace");
  return d;
}

HeightmapData read_oiio(const std::string& path, const HeightmapOptions& o, const ProgressFn& progress,
                        nlohmann::json& settings) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw InputError(path, "", "cannot read as an image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  check_size(path, uint64_t(std::max(spec.width, 0)), uint64_t(std::max(spec.height, 0)));
  settings["input_format"] = std::string("oiio:") + in->format_name();
  const uint64_t w = uint64_t(spec.width), h = uint64_t(spec.height);
  std::vector<float> img(w * h);
  if (!in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, img.data()))
    throw InputError(path, "", "cannot read the image: " + in->geterror());
  HeightmapData d;
  d.width = uint32_t(w);
  d.height = uint32_t(h);
  d.heights.resize(w * h);
  for (uint64_t r = 0; r < h; ++r)  // image row 0 is the top, i.e. north
    std::copy(img.begin() + r * w, img.begin() + (r + 1) * w, d.heights.begin() + (h - 1 - r) * w);
  if (o.nodata) {
    for (float& v : d.heights)
      if (v == float(*o.nodata)) v = NAN;
    settings["nodata"] = *o.nodata;
  }
  const double s = o.scale.value_or(1.0);
  d.geo.step_x = d.geo.step_y = d.geo.spacing_x_m = d.geo.spacing_y_m = s;
  if (progress) progress(0.8, "reading");
  if (apply_nodata(d, std::nullopt) == 0) throw InputError(path, "", "every sample is no-data: nothing to ray-trace");
  return d;
}

}  // namespace

MetresPerRadian metres_per_radian(double lat, double a, double inv_f) {
  const double f = inv_f > 0 ? 1.0 / inv_f : 0.0, e2 = f * (2 - f);
  const double s = std::sin(lat), w = 1 - e2 * s * s;
  return {a * (1 - e2) / (w * std::sqrt(w)), a / std::sqrt(w) * std::cos(lat)};
}

std::string points_crs_wkt(const std::string& text) {
  GdalSession session;
  OGRSpatialReference srs;
  if (text.empty() || srs.SetFromUserInput(text.c_str()) != OGRERR_NONE)
    throw UsageError("--crs: cannot read '" + text + "' as a CRS (give EPSG:code, WKT or a PROJ string)" +
                     GdalSession::last());
  if (srs.IsGeographic())
    throw UsageError("--crs: '" + text + "' is geographic; --points takes x y in metres, so give a projected CRS");
  const char* unit_name = nullptr;
  const double unit = srs.GetLinearUnits(&unit_name);
  if (std::fabs(unit - 1.0) > 1e-12)
    throw UsageError("--crs: the linear unit of '" + text + "' is " + (unit_name ? unit_name : "?") +
                     ", not the metre the points are in");
  char* wkt = nullptr;
  const char* opts[] = {"FORMAT=WKT2_2018", "MULTILINE=NO", nullptr};
  if (srs.exportToWkt(&wkt, opts) != OGRERR_NONE || !wkt) {
    CPLFree(wkt);
    throw UsageError("--crs: '" + text + "' cannot be written as WKT" + GdalSession::last());
  }
  std::string out = wkt;
  CPLFree(wkt);
  return out;
}

HeightmapData import_heightmap(const std::string& input, const HeightmapOptions& o, const ProgressFn& progress) {
  auto in_range = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  auto text = [](double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::string(buf);
  };
  // The .nyh limits (heightmap/nyh.h): values the intersector can use as float32.
  if (!in_range(o.exaggeration, heightmap::kMinExaggeration, heightmap::kMaxExaggeration))
    throw UsageError("--exaggeration must be within [1e-6, 1e6], got " + text(o.exaggeration));
  if (o.scale && !in_range(*o.scale, heightmap::kMinSpacing, heightmap::kMaxSpacing))
    throw UsageError("--scale must be within [1e-9, 1e9] metres, got " + text(*o.scale));
  if (!o.points.empty() && o.spacing > 0 && !in_range(o.spacing, heightmap::kMinSpacing, heightmap::kMaxSpacing))
    throw UsageError("--spacing must be within [1e-9, 1e9] metres, got " + text(o.spacing));
  if (o.tile_level < 1 || o.tile_level > heightmap::kMaxTileLevel) throw UsageError("--tile-level must be in [1, 12]");
  nlohmann::json settings = {{"tool", "nytr-heightmap"}, {"exaggeration", o.exaggeration}};
  HeightmapData d;
  std::string source;
  if (!o.points.empty()) {
    if (!(o.spacing > 0) || !std::isfinite(o.spacing))
      throw UsageError("--points needs --spacing with a positive value in metres, got " + std::to_string(o.spacing));
    source = o.points;
    const std::string wkt = o.crs.empty() ? std::string() : points_crs_wkt(o.crs);  // a usage error before any work
    d = rasterise_points(o.points, o.spacing, scaled_progress(progress, 0, 0.8));
    d.geo.crs_wkt = wkt;
    settings["input_format"] = "points";
    settings["spacing"] = o.spacing;
    if (!o.crs.empty()) settings["crs"] = o.crs;
  } else {
    if (!o.crs.empty()) throw UsageError("--crs is for --points; a raster's CRS comes from the raster");
    source = input;
    check_input_file(input);  // a regular file: GDAL and OpenImageIO would block on a FIFO
    if (is_image_extension(file_extension(input)))
      d = read_oiio(input, o, progress, settings);
    else
      d = read_gdal(input, o, progress, settings);
  }
  if (o.scale) settings["scale"] = *o.scale;
  d.geo.exaggeration = o.exaggeration;
  {
    float lo = INFINITY, hi = -INFINITY;
    for (uint64_t i = 0; i < d.heights.size(); ++i)
      if (!heightmap::is_nodata(d.nodata.empty() ? nullptr : d.nodata.data(), i)) {
        lo = std::min(lo, d.heights[i]);
        hi = std::max(hi, d.heights[i]);
      }
    if (std::string problem = heightmap::georeference_problem(d.geo, lo, hi, d.width, d.height); !problem.empty())
      throw InputError(source, "", problem);
  }
  d.tile_level = o.tile_level;
  d.source_path = std::filesystem::absolute(source).lexically_normal().string();
  d.source_hash = hash_file_hex(source);
  d.settings_json = settings.dump();
  return d;
}

int run_heightmap(const HeightmapCommand& cmd, const ProgressFn& progress) {
  if (cmd.input.empty() == cmd.points.empty()) throw UsageError("give either INPUT or --points FILE");
  check_output_extension(cmd.output, {"nyh"});
  check_output_not_input(cmd.output, {cmd.input, cmd.points});
  HeightmapData d = import_heightmap(cmd.input, cmd, progress);
  if (progress && !progress(0.85, "writing")) throw RuntimeError("cancelled");
  heightmap::write_heightmap(cmd.output, d);
  if (progress) progress(1.0, "done");
  return 0;
}

}  // namespace nytr::tools
