// A walk over a PLY file before assimp reads it: assimp 5.2 hangs on a header without
// `end_header` and reports a truncated body as "index out of range". This checks the header, the
// body's length, the vertex coordinates and the face indices, with a line (ASCII) or byte
// (binary) for each error.
#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string_view>

#include "core/error.h"
#include "import.h"

namespace nytr::mesh {
namespace {

// A vertex index as the file wrote it: an integer when it is one, else the number (a cast of
// 2.7e57 to an integer is undefined).
std::string index_text(double x) {
  if (x == std::floor(x) && std::abs(x) < 9e15) return std::to_string(int64_t(x));  // (NaN fails both)
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

struct Property {
  std::string name;
  bool list = false;
  std::string count_type, type;
};
struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
};

int type_size(const std::string& t) {
  if (t == "char" || t == "int8" || t == "uchar" || t == "uint8") return 1;
  if (t == "short" || t == "int16" || t == "ushort" || t == "uint16") return 2;
  if (t == "int" || t == "int32" || t == "uint" || t == "uint32" || t == "float" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

bool is_float(const std::string& t) { return t == "float" || t == "float32" || t == "double" || t == "float64"; }

// Bounds on what assimp is handed: items per element, and vertices per face (assimp's polygon
// triangulation is quadratic or worse in the vertex count).
constexpr uint64_t kMaxElementCount = uint64_t(1) << 31;
constexpr double kMaxFaceVertices = 1024;

bool is_coordinate(const Element& e, const Property& p) {
  return e.name == "vertex" && !p.list && (p.name == "x" || p.name == "y" || p.name == "z");
}
bool is_face_indices(const Element& e, const Property& p) {
  return e.name == "face" && p.list && (p.name == "vertex_indices" || p.name == "vertex_index");
}

// A binary value of type t at p as a double.
double load(const uint8_t* p, const std::string& t, bool swap) {
  uint8_t b[8];
  const int n = std::clamp(type_size(t), 0, 8);
  std::memcpy(b, p, size_t(n));
  if (swap) std::reverse(b, b + n);
  auto as = [&](auto v) {
    std::memcpy(&v, b, sizeof v);
    return double(v);
  };
  if (t == "char" || t == "int8") return as(int8_t());
  if (t == "uchar" || t == "uint8") return as(uint8_t());
  if (t == "short" || t == "int16") return as(int16_t());
  if (t == "ushort" || t == "uint16") return as(uint16_t());
  if (t == "int" || t == "int32") return as(int32_t());
  if (t == "uint" || t == "uint32") return as(uint32_t());
  if (t == "float" || t == "float32") return as(float());
  return as(double());
}

}  // namespace

void check_ply(const std::string& path, const std::vector<uint8_t>& bytes) {
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  size_t pos = 0;
  int line_no = 0;
  std::string format;
  std::vector<Element> elements;
  bool ended = false;
  auto line_error = [&](const std::string& m) { throw InputError(path, "line " + std::to_string(line_no), m); };
  while (pos < text.size() && !ended) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    // The header is ASCII text; assimp splits it differently around NUL and other control bytes.
    for (size_t i = 0; i < line.size(); ++i)
      if (const unsigned char c = static_cast<unsigned char>(line[i]); (c < 0x20 && c != '\t') || c >= 0x7f)
        line_error("byte " + std::to_string(i + 1) + " of the header line is not printable ASCII");
    std::vector<std::string> t;
    for (size_t i = 0; i < line.size();) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
      if (j > i) t.emplace_back(line.substr(i, j - i));
      i = j;
    }
    if (line_no == 1) {
      if (t.size() != 1 || t[0] != "ply") line_error("not a PLY file (no 'ply' line at the start)");
      continue;
    }
    if (t.empty() || t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "format") {
      // One format line, exactly as the PLY specification writes it: assimp takes the first of
      // two and reads "ascii ci\tply" as ASCII, so a second line made this check read a different
      // file from the one assimp read (it then leaked its half-built mesh).
      if (!format.empty()) line_error("a second 'format' line");
      if (t.size() != 3 || (t[1] != "ascii" && t[1] != "binary_little_endian" && t[1] != "binary_big_endian") ||
          t[2] != "1.0")
        line_error("expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      format = t[1];
    } else if (t[0] == "element") {
      Element e;
      uint64_t n = 0;
      if (t.size() != 3 || std::from_chars(t[2].data(), t[2].data() + t[2].size(), n).ec != std::errc())
        line_error("expected 'element NAME COUNT'");
      e.name = t[1];
      e.count = n;
      elements.push_back(e);
    } else if (t[0] == "property") {
      if (elements.empty()) line_error("'property' before the first 'element'");
      Property p;
      if (t.size() == 5 && t[1] == "list") {
        p.list = true;
        p.count_type = t[2];
        p.type = t[3];
        p.name = t[4];
        if (!type_size(p.count_type) || !type_size(p.type)) line_error("unknown property type");
      } else if (t.size() == 3) {
        p.type = t[1];
        p.name = t[2];
        if (!type_size(p.type)) line_error("unknown property type '" + p.type + "'");
      } else {
        line_error("expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME'");
      }
      elements.back().properties.push_back(p);
    } else if (t[0] == "end_header") {
      ended = true;
    } else {
      line_error("unexpected '" + t[0] + "' in the header");
    }
  }
  if (!ended)
    throw InputError(path, "line " + std::to_string(line_no), "the header has no 'end_header' line (truncated file?)");
  if (format.empty()) throw InputError(path, "line 2", "no 'format' line in the header");
  // What assimp reads must be what the data is: one vertex element with x, y and z, integer list
  // counts and indices, counts the rest of the file can hold.
  const uint64_t body = bytes.size() >= pos ? bytes.size() - pos : 0;
  uint64_t vertex_count = 0, material_count = 0;
  bool have_vertex = false;
  for (const Element& e : elements) {
    const std::string at = "element '" + e.name + "'";
    if (e.name == "vertex") {
      if (have_vertex) throw InputError(path, at, "a second 'vertex' element");
      have_vertex = true;
      vertex_count = e.count;
      for (const char* axis : {"x", "y", "z"})
        if (std::none_of(e.properties.begin(), e.properties.end(),
                         [&](const Property& p) { return !p.list && p.name == axis; }))
          throw InputError(path, at, std::string("vertices have no '") + axis + "' coordinate property");
    }
    if (e.name == "material") material_count = e.count;
    if (e.name == "tristrips") throw InputError(path, at, "triangle strips are not supported (use faces)");
    if (e.count > kMaxElementCount)
      throw InputError(path, at, std::to_string(e.count) + " items (at most " + std::to_string(kMaxElementCount) + ")");
    if (e.count > 0 && e.properties.empty()) throw InputError(path, at, "items without properties");
    // Every item takes at least one byte per property (binary) or two characters (ASCII).
    uint64_t least = 0;
    for (size_t i = 0; i < e.properties.size(); ++i) {
      const Property& p = e.properties[i];
      for (size_t j = 0; j < i; ++j)
        if (e.properties[j].name == p.name) throw InputError(path, at, "property '" + p.name + "' given twice");
      if (p.list && (is_float(p.count_type) || (is_float(p.type) && is_face_indices(e, p))))
        throw InputError(path, at, "list '" + p.name + "' needs integer counts and indices");
      least += format == "ascii" ? 2 : uint64_t(p.list ? type_size(p.count_type) : type_size(p.type));
    }
    if (least > 0 && e.count > body / least)
      throw InputError(path, at,
                       std::to_string(e.count) + " items cannot fit in the " + std::to_string(body) +
                           " bytes after the header (truncated file?)");
  }
  if (!have_vertex) throw InputError(path, "header", "no 'vertex' element");
  auto check_list_length = [&](const Element& e, const Property& p, uint64_t item, double n, const std::string& at) {
    if (!is_face_indices(e, p)) return;
    if (n < 3)
      throw InputError(
          path, at,
          "face " + std::to_string(item) + " has " + std::to_string(uint64_t(n)) + " vertices (at least 3 needed)");
    if (n > double(kMaxFaceVertices))
      throw InputError(path, at,
                       "face " + std::to_string(item) + " has " + std::to_string(uint64_t(n)) + " vertices (at most " +
                           std::to_string(uint64_t(kMaxFaceVertices)) + ")");
  };
  auto check_scalar = [&](const Element& e, const Property& p, uint64_t item, double v, const std::string& at) {
    if (is_coordinate(e, p) && !std::isfinite(float(v)))
      throw InputError(
          path, at, std::string(std::isnan(v) ? "NaN" : "infinite") + " coordinate in vertex " + std::to_string(item));
    // Two corners at denormal coordinates (1e-44) make assimp's triangulation abort on its own
    // consistency assert (ply_fuzz); no model needs them, so they are refused with a clear message.
    if (is_coordinate(e, p) && v != 0 && std::abs(float(v)) < std::numeric_limits<float>::min())
      throw InputError(path, at,
                       "coordinate " + index_text(v) + " in vertex " + std::to_string(item) +
                           " is below float's normal range (1.2e-38); write it as 0");
    if (e.name == "face" && p.name == "material_index" &&
        !(v >= 0 && v < double(std::max<uint64_t>(material_count, 1))))
      throw InputError(path, at,
                       "face " + std::to_string(item) + ": material index " + index_text(v) + " is out of range (" +
                           std::to_string(material_count) + " materials)");
  };

  if (format == "ascii") {
    // A stream of numbers; items need not keep to one line.
    auto next = [&](const Element& e, uint64_t item, double& v) {
      for (;;) {
        while (pos < text.size() && (text[pos] == ' ' || text[pos] == '\t' || text[pos] == '\r')) ++pos;
        if (pos >= text.size())
          throw InputError(path, "line " + std::to_string(line_no),
                           "file ends in " + e.name + " " + std::to_string(item) + " of " + std::to_string(e.count) +
                               " (truncated)");
        if (text[pos] == '\n') {
          ++pos;
          ++line_no;
          continue;
        }
        size_t j = pos;
        while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
        std::string_view tok = text.substr(pos, j - pos);
        pos = j;
        if (!tok.empty() && tok[0] == '+') tok.remove_prefix(1);
        auto [end, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
        if (ec != std::errc() || end != tok.data() + tok.size())
          throw InputError(path, "line " + std::to_string(line_no),
                           "expected a number, found '" + std::string(tok) + "'");
        return;
      }
    };
    ++line_no;  // the first body line
    for (const Element& e : elements)
      for (uint64_t i = 0; i < e.count; ++i)
        for (const Property& p : e.properties) {
          double v;
          next(e, i, v);
          if (!p.list) {
            check_scalar(e, p, i, v, "line " + std::to_string(line_no));
            continue;
          }
          if (!(v >= 0) || v != std::floor(v) || v > 4294967295.0)
            throw InputError(path, "line " + std::to_string(line_no), "bad list length");
          check_list_length(e, p, i, v, "line " + std::to_string(line_no));
          for (uint64_t k = 0, n = uint64_t(v); k < n; ++k) {
            double x;
            next(e, i, x);
            if (is_face_indices(e, p) && (!(x >= 0) || x != std::floor(x) || x >= double(vertex_count)))
              throw InputError(path, "line " + std::to_string(line_no),
                               "face " + std::to_string(i) + ": vertex index " + index_text(x) + " is out of range (" +
                                   std::to_string(vertex_count) + " vertices)");
          }
        }
    // Only white space after the last item: assimp reads on past the declared items, and fails on
    // what follows after it has built its mesh, which it then leaks (ply_fuzz).
    for (; pos < text.size(); ++pos) {
      const char c = text[pos];
      if (c == '\n') {
        ++line_no;
      } else if (c != ' ' && c != '\t' && c != '\r') {
        throw InputError(
            path, "line " + std::to_string(line_no),
            "data after the last item the header declares (" + std::to_string(text.size() - pos) + " bytes)");
      }
    }
    return;
  }

  const bool swap = (format == "binary_big_endian") != (std::endian::native == std::endian::big);
  auto need = [&](const Element& e, uint64_t item, uint64_t n) {
    if (bytes.size() - pos < n)
      throw InputError(
          path, "byte " + std::to_string(bytes.size()),
          "file ends in " + e.name + " " + std::to_string(item) + " of " + std::to_string(e.count) + " (truncated)");
  };
  if (pos > bytes.size()) pos = bytes.size();
  for (const Element& e : elements)
    for (uint64_t i = 0; i < e.count; ++i)
      for (const Property& p : e.properties) {
        if (!p.list) {
          int s = type_size(p.type);
          need(e, i, uint64_t(s));
          check_scalar(e, p, i, load(bytes.data() + pos, p.type, swap), "byte " + std::to_string(pos));
          pos += size_t(s);
          continue;
        }
        int cs = type_size(p.count_type), s = type_size(p.type);
        need(e, i, uint64_t(cs));
        double n = load(bytes.data() + pos, p.count_type, swap);
        if (!(n >= 0) || n != std::floor(n) || n > 4294967295.0)
          throw InputError(path, "byte " + std::to_string(pos), "bad list length");
        check_list_length(e, p, i, n, "byte " + std::to_string(pos));
        pos += size_t(cs);
        need(e, i, uint64_t(n) * uint64_t(s));
        for (uint64_t k = 0; k < uint64_t(n); ++k, pos += size_t(s)) {
          if (!is_face_indices(e, p)) continue;
          double x = load(bytes.data() + pos, p.type, swap);
          if (!(x >= 0) || x != std::floor(x) || x >= double(vertex_count))
            throw InputError(path, "byte " + std::to_string(pos),
                             "face " + std::to_string(i) + ": vertex index " + index_text(x) + " is out of range (" +
                                 std::to_string(vertex_count) + " vertices)");
        }
      }
}

}  // namespace nytr::mesh
