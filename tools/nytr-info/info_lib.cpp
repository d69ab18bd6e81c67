#include "info_lib.h"

#include <cstdio>
#include <functional>
#include <map>

#include "core/error.h"
#include "core/file.h"
#include "geometry/nyg.h"

namespace nytr::info {
namespace {

using Printer = std::function<void(const std::string&, std::ostream&, const InfoOptions&)>;

// Adding a file type is one line here and one function.
const std::map<std::string, Printer>& printers() {
  static const std::map<std::string, Printer> table = {
      {"nyg", print_geometry_info},
  };
  return table;
}

std::string vec3(const Vec3& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%.9g, %.9g, %.9g)", v.x, v.y, v.z);
  return buf;
}

}  // namespace

void print_info(const std::string& path, std::ostream& out, const InfoOptions& options) {
  const std::string ext = file_extension(path);
  auto it = printers().find(ext);
  if (it == printers().end()) {
    std::string known;
    for (const auto& [e, fn] : printers()) known += (known.empty() ? "." : ", .") + e;
    throw InputError(path, "", "unsupported file type" + (ext.empty() ? std::string() : " '." + ext + "'") +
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
    out << "    " << i << " " << f.materials()[i].name << " (" << per_material[i] << " triangles): " << f.materials()[i].tree_json
        << "\n";
  out << "  source:    " << f.source_path() << "\n";
  out << "  source hash (xxh64): " << (f.source_hash().empty() ? "-" : f.source_hash()) << "\n";
  out << "  settings:  " << f.settings_json() << "\n";
  out << "  made by:   " << f.tool_version() << "\n";
  if (options.sections) {
    out << "  sections (" << f.sections().size() << "):\n";
    for (const auto& s : f.sections())
      out << "    " << s.name << " (id " << s.id << "): offset " << s.offset << ", " << s.size << " bytes, " << s.count
          << " elements\n";
  }
}

}  // namespace nytr::info
