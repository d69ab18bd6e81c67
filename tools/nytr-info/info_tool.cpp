#include "info_tool.h"

#include <cstdio>
#include <functional>
#include <map>
#include <set>

#include "core/error.h"
#include "core/file.h"
#include "film/film.h"
#include "geometry/nyg.h"
#include "heightmap/nyh.h"

namespace nytr::tools {
namespace {

using Printer = std::function<void(const std::string&, std::ostream&, const InfoOptions&)>;

// Adding a file type is one line here and one function.
const std::map<std::string, Printer>& printers() {
  static const std::map<std::string, Printer> table = {
      {"nyg", print_geometry_info}, {"exr", print_image_info},      {"nyh", print_heightmap_info},
      {"nyp", print_photon_info},   {"nyi", print_irradiance_info},
  };
  return table;
}

std::string vec3(const Vec3& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%.9g, %.9g, %.9g)", v.x, v.y, v.z);
  return buf;
}

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

}  // namespace

std::string crs_summary(const std::string& wkt) {
  if (wkt.empty()) return "none";
  const size_t bracket = wkt.find('[');
  const size_t q0 = wkt.find('"'), q1 = q0 == std::string::npos ? q0 : wkt.find('"', q0 + 1);
  if (bracket == std::string::npos || q1 == std::string::npos || q0 < bracket)
    return "(unparsed WKT, " + std::to_string(wkt.size()) + " characters)";
  return wkt.substr(q0 + 1, q1 - q0 - 1) + " (" + wkt.substr(0, bracket) + ")";
}

namespace {

// What an intermediate file (.nyg, .nyh) says it was made from, with labels padded to `width`
// columns, and its section table when asked.
template <class File>
void print_provenance(std::ostream& out, const File& f, size_t width, bool sections) {
  auto label = [&](const std::string& l) {
    return "  " + l + std::string(width > l.size() ? width - l.size() : 1, ' ');
  };
  out << label("source:") << f.source_path() << "\n";
  out << "  source hash (xxh64): " << (f.source_hash().empty() ? "-" : f.source_hash()) << "\n";
  out << label("settings:") << f.settings_json() << "\n";
  out << label("made by:") << f.tool_version() << "\n";
  if (!sections) return;
  out << "  sections (" << f.sections().size() << "):\n";
  for (const auto& s : f.sections())
    out << "    " << s.name << " (id " << s.id << "): offset " << s.offset << ", " << s.size << " bytes, " << s.count
        << " elements\n";
}

}  // namespace

void print_info(const std::string& path, std::ostream& out, const InfoOptions& options) {
  const std::string ext = file_extension(path);
  check_input_file(path);  // a regular file, before any reader opens it
  auto it = printers().find(ext);
  if (it == printers().end()) {
    std::string known;
    for (const auto& [e, fn] : printers()) known += (known.empty() ? "." : ", .") + e;
    throw InputError(path, "",
                     "unsupported file type" + (ext.empty() ? std::string() : " '." + ext + "'") +
                         " (nytr-info reads " + known + ")");
  }
  it->second(path, out, options);
}

void print_geometry_info(const std::string& path, std::ostream& out, const InfoOptions& options) {
  geometry::GeometryFile f = geometry::GeometryFile::open(path);
  out << path << ": nytr geometry (.nyg) version " << f.version() << ", " << f.file_size() << " bytes\n";
  out << "  vertices:  " << f.vertex_count() << "\n";
  out << "  triangles: " << f.triangle_count() << "\n";
  out << "  normals:   " << (f.normals() ? "yes" : "no") << "\n";
  out << "  uvs:       " << (f.uvs() ? "yes" : "no") << "\n";
  out << "  bounds:    " << vec3(f.bounds().lo) << " - " << vec3(f.bounds().hi) << "\n";
  std::vector<uint32_t> per_object(f.object_names().size()), per_material(f.materials().size());
  for (uint32_t t = 0; t < f.triangle_count(); ++t) {
    ++per_object[f.triangle_object()[t]];
    ++per_material[f.triangle_material()[t]];
  }
  out << "  objects (" << f.object_names().size() << "):\n";
  for (size_t i = 0; i < f.object_names().size(); ++i)
    out << "    " << i << " " << f.object_names()[i] << " (" << per_object[i] << " triangles)\n";
  out << "  materials (" << f.materials().size() << "):\n";
  for (size_t i = 0; i < f.materials().size(); ++i)
    out << "    " << i << " " << f.materials()[i].name << " (" << per_material[i]
        << " triangles): " << f.materials()[i].tree_json << "\n";
  print_provenance(out, f, 11, options.sections);
}

void print_image_info(const std::string& path, std::ostream& out, const InfoOptions&) {
  // Headers only: a 1080p path-C frame is hundreds of megabytes of pixels nothing here prints.
  film::ExrHeader img = film::read_exr_header(path);
  out << path << ": OpenEXR " << img.width << "x" << img.height << ", " << img.channels.size() << " channels";
  if (!img.parts.empty()) {
    out << " in part 0 of " << img.parts.size() << " (";
    for (size_t p = 0; p < img.parts.size(); ++p) out << (p ? ", " : "") << img.parts[p];
    out << ")";
  }
  out << "\n";
  // Channels grouped by layer ("light.key.R" -> layer "light.key").
  std::map<std::string, std::vector<std::string>> layers;
  auto add = [&](const std::string& name, const char* type) {
    auto dot = name.rfind('.');
    std::string layer = dot == std::string::npos ? "(beauty)" : name.substr(0, dot);
    layers[layer].push_back((dot == std::string::npos ? name : name.substr(dot + 1)) + type);
  };
  const std::set<std::string> uints(img.uint_channels.begin(), img.uint_channels.end());
  for (const auto& name : img.channels)
    if (!uints.count(name)) add(name, "");
  for (const auto& name : img.uint_channels) add(name, " (uint)");
  out << "  layers:\n";
  for (const auto& [layer, chans] : layers) {
    out << "    " << layer << ":";
    for (const auto& ch : chans) out << " " << ch;
    out << "\n";
  }
  out << "  attributes:\n";
  for (const auto& [key, value] : img.attributes) {
    if (key.rfind("nytr/", 0) != 0 && key.rfind("cryptomatte/", 0) != 0) continue;
    std::string v = value.size() > 100 ? value.substr(0, 97) + "..." : value;
    out << "    " << key << ": " << v << "\n";
  }
}

void print_heightmap_info(const std::string& path, std::ostream& out, const InfoOptions& options) {
  heightmap::HeightmapFile f = heightmap::HeightmapFile::open(path);
  const heightmap::Georeference& g = f.georeference();
  const uint64_t n = f.sample_count(), holes = n - f.valid_count();
  out << path << ": nytr heightmap (.nyh) version " << f.version() << ", " << f.file_size() << " bytes\n";
  out << "  size:         " << f.width() << " x " << f.height() << " samples (" << (f.width() - 1) << " x "
      << (f.height() - 1) << " cells), tiles of 2^" << f.tile_level() << " cells\n";
  out << "  spacing:      " << num(g.spacing_x_m) << " m east, " << num(g.spacing_y_m) << " m north\n";
  out << "  extent:       " << num((f.width() - 1) * g.spacing_x_m) << " m x " << num((f.height() - 1) * g.spacing_y_m)
      << " m (sample centres)\n";
  out << "  exaggeration: " << num(g.exaggeration) << "\n";
  out << "  heights:      " << num(f.height_min()) << " .. " << num(f.height_max())
      << " m (valid samples, before exaggeration)\n";
  char pct[32];
  std::snprintf(pct, sizeof pct, "%.3g", 100.0 * double(holes) / double(n));
  out << "  no-data:      " << holes << " of " << n << " samples (" << pct << " %)\n";
  out << "  CRS:          " << crs_summary(g.crs_wkt) << (g.geographic ? ", geographic" : "") << "\n";
  const char* unit = g.geographic ? " degrees" : g.crs_wkt.empty() ? " (no CRS: metres)" : " CRS units";
  out << "  origin:       (" << num(g.origin_x) << ", " << num(g.origin_y) << ") south-west sample\n";
  out << "  step:         (" << num(g.step_x) << ", " << num(g.step_y) << ")" << unit << " between samples\n";
  out << "  north-east:   (" << num(g.origin_x + (f.width() - 1) * g.step_x) << ", "
      << num(g.origin_y + (f.height() - 1) * g.step_y) << ") north-east sample\n";
  out << "  samples are:  " << (g.pixel_is_point ? "points (pixel-is-point)" : "pixel centres (pixel-is-area)") << "\n";
  print_provenance(out, f, 14, options.sections);
  if (options.sections && !g.crs_wkt.empty()) out << "  CRS WKT:      " << g.crs_wkt << "\n";
}

int run_info(const InfoCommand& cmd, std::ostream& out) {
  for (const std::string& f : cmd.files) print_info(f, out, cmd);
  out.flush();
  return 0;
}

}  // namespace nytr::tools
