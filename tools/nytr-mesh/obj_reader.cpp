// Wavefront OBJ and MTL. Read directly rather than through assimp: assimp 5.2's OBJ importer drops
// `illum` (3..10 all become Gouraud), gives faces before the first `usemtl` the wrong material and
// sends a repeated `o` name's faces to the previous object; and reading the text ourselves gives
// every error its line number.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <string_view>

#include "core/error.h"
#include "core/file.h"
#include "core/log.h"
#include "import.h"

namespace fs = std::filesystem;

namespace nytr::mesh {
namespace {

struct Line {
  int number = 0;
  std::string_view text;                 // without comment and line ending
  std::vector<std::string_view> tokens;  // whitespace-separated
  // Everything after the first token, trimmed: names and file names may contain spaces.
  std::string rest() const {
    if (tokens.size() < 2) return {};
    size_t begin = size_t(tokens[1].data() - text.data());
    size_t end = text.find_last_not_of(" \t");
    return std::string(text.substr(begin, end + 1 - begin));
  }
};

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Calls fn(line) for each non-empty line; a trailing backslash continues a line.
template <class Fn>
void for_each_line(const std::string& path, const std::string& text, Fn&& fn) {
  if (size_t nul = text.find('\0'); nul != std::string::npos)
    throw InputError(path, "byte " + std::to_string(nul), "not a text file (NUL byte)");
  size_t pos = 0;
  int number = 0;
  std::string joined;
  while (pos < text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    ++number;
    std::string_view raw(text.data() + pos, eol - pos);
    pos = eol + 1;
    int first_number = number;
    joined.assign(raw);
    while (!joined.empty() && (joined.back() == '\r' || is_space(joined.back()))) joined.pop_back();
    while (!joined.empty() && joined.back() == '\\' && pos < text.size()) {
      joined.pop_back();
      size_t e2 = text.find('\n', pos);
      if (e2 == std::string::npos) e2 = text.size();
      joined.append(text, pos, e2 - pos);
      pos = e2 + 1;
      ++number;
      while (!joined.empty() && (joined.back() == '\r' || is_space(joined.back()))) joined.pop_back();
    }
    Line line;
    line.number = first_number;
    line.text = joined;
    size_t start = line.text.find_first_not_of(" \t\v\f");
    if (start == std::string_view::npos || line.text[start] == '#') continue;
    line.text = line.text.substr(start);
    for (size_t i = 0; i < line.text.size();) {
      while (i < line.text.size() && is_space(line.text[i])) ++i;
      size_t j = i;
      while (j < line.text.size() && !is_space(line.text[j])) ++j;
      if (j > i) line.tokens.push_back(line.text.substr(i, j - i));
      i = j;
    }
    fn(line);
  }
}

std::string where(const Line& l) { return "line " + std::to_string(l.number); }

bool parse_number(std::string_view s, double& out) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

bool equals_ci(std::string_view a, std::string_view b) {
  return a.size() == b.size() &&
         std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) { return std::tolower(x) == std::tolower(y); });
}

// The largest magnitude a value may have: what survives conversion to float (the .nyg and the
// renderer store floats).
constexpr double kMaxValue = 3.4028234663852886e38;

std::string decimal(double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// Token i of `line` as a finite number that a float holds.
double number_at(const std::string& path, const Line& line, size_t i, const char* what) {
  double v;
  if (i >= line.tokens.size())
    throw InputError(path, where(line), std::string("'") + std::string(line.tokens[0]) + "': expected " + what);
  if (!parse_number(line.tokens[i], v))
    throw InputError(path, where(line),
                     std::string("'") + std::string(line.tokens[0]) + "': expected " + what + ", found '" +
                         std::string(line.tokens[i]) + "'");
  if (!std::isfinite(v))
    throw InputError(path, where(line),
                     std::string("'") + std::string(line.tokens[0]) + "': " + (std::isnan(v) ? "NaN" : "infinite") +
                         " value '" + std::string(line.tokens[i]) + "'");
  if (std::abs(v) > kMaxValue)
    throw InputError(path, where(line),
                     std::string("'") + std::string(line.tokens[0]) + "': value '" + std::string(line.tokens[i]) +
                         "' is out of float range");
  return v;
}

Rgb parse_color(const std::string& path, const Line& line) {
  if (line.tokens.size() >= 2 && (line.tokens[1] == "spectral" || line.tokens[1] == "xyz"))
    throw InputError(path, where(line), "'" + std::string(line.tokens[0]) + "': only RGB colours are supported");
  Rgb c;
  c[0] = number_at(path, line, 1, "an RGB colour");
  // One value means grey (MTL spec: g and b default to r).
  c[1] = line.tokens.size() > 2 ? number_at(path, line, 2, "an RGB colour") : c[0];
  c[2] = line.tokens.size() > 3 ? number_at(path, line, 3, "an RGB colour") : c[0];
  if (c[0] < 0 || c[1] < 0 || c[2] < 0)
    throw InputError(path, where(line),
                     "'" + std::string(line.tokens[0]) + "': colour components must not be negative");
  // Kd, Ks and Tf are fractions of light reflected or transmitted; Ke is emitted radiance, bounded
  // only by what a float holds.
  const bool fraction = !equals_ci(line.tokens[0], "Ke");
  for (double v : c)
    if (v > (fraction ? 1.0 : kMaxValue))
      throw InputError(path, where(line),
                       "'" + std::string(line.tokens[0]) + "': component " + decimal(v) +
                           (fraction ? " is above 1 (a reflectance or transmittance is a fraction in [0, 1])"
                                     : " is out of float range"));
  return c;
}

// The file name of a map_* statement, after its options (MTL spec: -blendu on, -o u v w, ...).
std::string map_file(const std::string& path, const Line& line) {
  static const std::map<std::string, int> fixed_args = {{"-blendu", 1}, {"-blendv", 1}, {"-boost", 1}, {"-mm", 2},
                                                        {"-texres", 1}, {"-clamp", 1},  {"-bm", 1},    {"-imfchan", 1},
                                                        {"-type", 1},   {"-cc", 1}};
  size_t i = 1;
  while (i < line.tokens.size() && line.tokens[i].size() > 1 && line.tokens[i][0] == '-') {
    std::string opt(line.tokens[i]);
    ++i;
    if (opt == "-o" || opt == "-s" || opt == "-t") {
      double v;
      for (int k = 0; k < 3 && i < line.tokens.size() && parse_number(line.tokens[i], v); ++k) ++i;
    } else if (auto it = fixed_args.find(opt); it != fixed_args.end()) {
      i += size_t(it->second);
    } else {
      throw InputError(path, where(line), "'" + std::string(line.tokens[0]) + "': unknown option '" + opt + "'");
    }
  }
  if (i >= line.tokens.size())
    throw InputError(path, where(line), "'" + std::string(line.tokens[0]) + "': expected a file name");
  size_t begin = size_t(line.tokens[i].data() - line.text.data());
  return std::string(line.text.substr(begin));
}

std::string absolute_near(const std::string& base_file, const std::string& name) {
  fs::path p(name);
  if (p.is_relative()) p = fs::absolute(fs::path(base_file)).parent_path() / p;
  return p.lexically_normal().string();
}

// Faces above this many vertices are refused; below it, ear clipping in a file gets a budget of
// point-in-triangle tests (a second or so of work, plus 16 per byte of the file, far more than
// ordinary n-gons need) and the face that exhausts it is refused too. Both name the line, so a
// hostile 200k-vertex polygon costs milliseconds instead of minutes.
constexpr size_t kMaxFaceVertices = 65536;
constexpr uint64_t kTriangulationBudget = 200'000'000;

// Ear clipping in the polygon's best-fit plane (Newell normal), over a linked ring of corners with
// only the non-convex corners tested for lying inside an ear (the others cannot: see Eberly,
// "Triangulation by ear clipping"), found through a grid. A full turn of the ring without an ear
// (a self-intersecting or degenerate polygon) clips the current corner anyway, so the loop always
// ends. Returns false when the budget of containment tests runs out.
bool triangulate(const std::vector<Vec3>& p, std::vector<std::array<int, 3>>& out, uint64_t& budget) {
  const int n = int(p.size());
  out.clear();
  if (n == 3) {
    out.push_back({0, 1, 2});
    return true;
  }
  glm::dvec3 normal(0.0);
  for (int i = 0; i < n; ++i) {
    glm::dvec3 a(p[i]), b(p[(i + 1) % n]);
    normal += glm::dvec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
  }
  glm::dvec3 an = glm::abs(normal);
  int drop = an.x > an.y ? (an.x > an.z ? 0 : 2) : (an.y > an.z ? 1 : 2);
  if (!(an[drop] > 0) || !std::isfinite(an[drop])) {  // no plane: a fan
    for (int i = 1; i + 1 < n; ++i) out.push_back({0, i, i + 1});
    return true;
  }
  const int u = (drop + 1) % 3, v = (drop + 2) % 3;
  const double sign = normal[drop] > 0 ? 1.0 : -1.0;
  const size_t count = p.size();
  std::vector<glm::dvec2> q(count);
  for (int i = 0; i < n; ++i) q[size_t(i)] = glm::dvec2(p[i][u], p[i][v]);
  auto cross = [&](int a, int b, int c) {
    const glm::dvec2 &A = q[size_t(a)], &B = q[size_t(b)], &C = q[size_t(c)];
    return sign * ((B.x - A.x) * (C.y - A.y) - (B.y - A.y) * (C.x - A.x));
  };
  std::vector<int> prev(count), next(count);
  for (int i = 0; i < n; ++i) prev[size_t(i)] = (i + n - 1) % n, next[size_t(i)] = (i + 1) % n;
  std::vector<char> concave(count), removed(count, 0);
  for (int i = 0; i < n; ++i) concave[size_t(i)] = cross(prev[size_t(i)], i, next[size_t(i)]) <= 0;
  // The concave corners in a uniform grid over the polygon's bounds (about one per cell), so that
  // an ear test looks only at the cells its triangle's bounds overlap.
  glm::dvec2 lo(q[0]), hi(q[0]);
  for (const glm::dvec2& x : q) lo = glm::min(lo, x), hi = glm::max(hi, x);
  size_t concave_count = 0;
  for (char c : concave) concave_count += size_t(c);
  const int g = int(std::clamp(std::ceil(std::sqrt(double(concave_count))), 1.0, 1024.0));
  const glm::dvec2 extent = glm::max(hi - lo, glm::dvec2(1e-300));
  auto cell = [&](double x, int axis) {
    const double t = (x - lo[axis]) / extent[axis] * g;
    return t >= g ? g - 1 : t <= 0 ? 0 : int(t);  // NaN-safe: comparisons first
  };
  std::vector<std::vector<int>> grid(size_t(g) * size_t(g));
  auto insert = [&](int i) {
    grid[size_t(cell(q[size_t(i)].y, 1)) * size_t(g) + size_t(cell(q[size_t(i)].x, 0))].push_back(i);
  };
  for (int i = 0; i < n; ++i)
    if (concave[size_t(i)]) insert(i);
  auto update = [&](int i) {
    const bool c = cross(prev[size_t(i)], i, next[size_t(i)]) <= 0;
    if (c && !concave[size_t(i)]) insert(i);
    concave[size_t(i)] = c;
  };
  auto is_ear = [&](int a, int b, int c) {
    if (concave[size_t(b)]) return false;
    const glm::dvec2 tlo = glm::min(q[size_t(a)], glm::min(q[size_t(b)], q[size_t(c)]));
    const glm::dvec2 thi = glm::max(q[size_t(a)], glm::max(q[size_t(b)], q[size_t(c)]));
    const int x0 = cell(tlo.x, 0), x1 = cell(thi.x, 0), y0 = cell(tlo.y, 1), y1 = cell(thi.y, 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        std::vector<int>& list = grid[size_t(y) * size_t(g) + size_t(x)];
        for (size_t j = 0; j < list.size();) {
          const int k = list[j];
          if (removed[size_t(k)] || !concave[size_t(k)]) {  // stale: drop it
            list[j] = list.back();
            list.pop_back();
            continue;
          }
          ++j;
          if (k == a || k == c) continue;
          if (budget == 0) return false;
          --budget;
          if (cross(a, b, k) >= 0 && cross(b, c, k) >= 0 && cross(c, a, k) >= 0) return false;
        }
      }
    return true;
  };
  int remaining = n, cur = 0, stall = 0;
  while (remaining > 3) {
    if (budget == 0) return false;
    const int a = prev[size_t(cur)], c = next[size_t(cur)];
    if (is_ear(a, cur, c) || ++stall > remaining) {
      out.push_back({a, cur, c});
      removed[size_t(cur)] = 1;
      next[size_t(a)] = c;
      prev[size_t(c)] = a;
      --remaining;
      update(a);
      update(c);
      stall = 0;
      // On past c: continuing at c would clip a fan around a, whose ever longer triangles overlap
      // ever more grid cells (a quadratic cost on a 65536-gon); skipping one clips the ring's
      // corners alternately, so each turn halves it and the triangles stay local.
      cur = next[size_t(c)];
    } else {
      cur = c;
    }
  }
  out.push_back({prev[size_t(cur)], cur, next[size_t(cur)]});
  return budget > 0;
}

}  // namespace

std::vector<MtlMaterial> parse_mtl(const std::string& path, const MeshOptions& options, const std::string& model) {
  std::string text = read_file_text(path);
  auto texture = [&](const Line& line) {
    // The name goes into the shade tree (JSON text): printable UTF-8 only, like every name.
    const std::string file = map_file(path, line);
    check_name(file, path, where(line), "'" + std::string(line.tokens[0]) + "' file name");
    return resolve_reference(model.empty() ? path : model, file, options.allow_outside_files, path, where(line),
                             "texture", path);
  };
  std::vector<MtlMaterial> out;
  std::optional<double> tr;
  auto close = [&]() {
    if (!out.empty() && !out.back().d && tr) out.back().d = 1.0 - *tr;
    tr.reset();
  };
  for_each_line(path, text, [&](const Line& line) {
    std::string_view key = line.tokens[0];
    if (key == "newmtl") {
      close();
      MtlMaterial m;
      m.name = line.rest();
      if (m.name.empty()) throw InputError(path, where(line), "'newmtl': expected a material name");
      check_name(m.name, path, where(line), "'newmtl'");
      m.file = path;
      m.line = line.number;
      out.push_back(std::move(m));
      return;
    }
    bool known = equals_ci(key, "Kd") || equals_ci(key, "Ks") || equals_ci(key, "Ke") || equals_ci(key, "Tf") ||
                 equals_ci(key, "Ns") || equals_ci(key, "Ni") || equals_ci(key, "d") || equals_ci(key, "Tr") ||
                 equals_ci(key, "illum") || equals_ci(key, "map_Kd") || equals_ci(key, "map_Ks") ||
                 equals_ci(key, "map_Bump") || equals_ci(key, "bump") || equals_ci(key, "norm");
    if (!known) return;  // Ka, map_d, ... are not used by the mapping
    if (out.empty()) throw InputError(path, where(line), "'" + std::string(key) + "' before the first 'newmtl'");
    MtlMaterial& m = out.back();
    if (equals_ci(key, "Kd"))
      m.kd = parse_color(path, line);
    else if (equals_ci(key, "Ks"))
      m.ks = parse_color(path, line);
    else if (equals_ci(key, "Ke"))
      m.ke = parse_color(path, line);
    else if (equals_ci(key, "Tf"))
      m.tf = parse_color(path, line);
    else if (equals_ci(key, "Ns")) {
      m.ns = number_at(path, line, 1, "a number");
      if (*m.ns < 0) throw InputError(path, where(line), "'Ns': the exponent must not be negative");
    } else if (equals_ci(key, "Ni")) {
      m.ni = number_at(path, line, 1, "a number");
      if (*m.ni <= 0) throw InputError(path, where(line), "'Ni': the index of refraction must be positive");
    } else if (equals_ci(key, "d") || equals_ci(key, "Tr")) {
      size_t i = line.tokens.size() > 1 && line.tokens[1] == "-halo" ? 2 : 1;
      double v = number_at(path, line, i, "a number in [0, 1]");
      if (v < 0 || v > 1)
        throw InputError(path, where(line), "'" + std::string(key) + "': expected a number in [0, 1]");
      if (equals_ci(key, "d"))
        m.d = v;
      else
        tr = v;
    } else if (equals_ci(key, "illum")) {
      double v = number_at(path, line, 1, "an illumination model 0-10");
      if (v != std::floor(v) || v < 0 || v > 10)
        throw InputError(path, where(line), "'illum': expected an illumination model 0-10");
      m.illum = int(v);
    } else if (equals_ci(key, "map_Kd")) {
      m.map_kd = texture(line);
      m.map_kd_line = line.number;
    } else if (equals_ci(key, "map_Ks")) {
      m.map_ks = texture(line);
      m.map_ks_line = line.number;
    } else if (equals_ci(key, "norm")) {
      m.norm = texture(line);
      m.norm_line = line.number;
    } else {  // map_Bump, bump
      m.bump = texture(line);
      m.bump_line = line.number;
      for (size_t i = 1; i + 1 < line.tokens.size(); ++i)
        if (line.tokens[i] == "-bm") m.bump_multiplier = number_at(path, line, i + 1, "a bump multiplier");
    }
  });
  close();
  return out;
}

Imported read_obj(const std::string& path, const MeshOptions& options) {
  const std::string text = read_file_text(path);
  Imported out;
  std::map<std::string, MtlMaterial> library;
  std::vector<std::string> library_files;
  std::map<std::string, uint32_t> material_slot;  // name -> index in out.materials
  std::map<std::string, uint32_t> object_slot;
  uint32_t object = 0, material = 0;
  bool have_object = false, have_material = false;

  auto set_object = [&](const std::string& name) {
    auto [it, added] = object_slot.emplace(name, uint32_t(out.object_names.size()));
    if (added) out.object_names.push_back(name);
    object = it->second;
    have_object = true;
  };
  auto use_default_material = [&]() {
    auto [it, added] = material_slot.emplace("", uint32_t(out.materials.size()));  // "" is no usemtl name
    if (added) out.materials.push_back({"default", default_shade_tree()});
    material = it->second;
  };

  std::vector<Vec3> polygon;
  std::vector<Imported::Corner> polygon_corners;
  std::vector<bool> zero_normals;
  std::vector<std::array<int, 3>> triangles;
  uint64_t budget = kTriangulationBudget + 16 * uint64_t(text.size());
  bool warned_zero_normal = false;
  for_each_line(path, text, [&](const Line& line) {
    std::string_view key = line.tokens[0];
    if (key == "v") {
      Vec3 p;
      for (int k = 0; k < 3; ++k) p[k] = float(number_at(path, line, size_t(1 + k), "3 coordinates"));
      if (!is_finite(p)) throw InputError(path, where(line), "'v': coordinate out of float range");
      out.positions.push_back(p);
    } else if (key == "vt") {
      Vec2 t;
      t.x = float(number_at(path, line, 1, "a texture coordinate"));
      t.y = line.tokens.size() > 2 ? float(number_at(path, line, 2, "a texture coordinate")) : 0.f;
      if (!std::isfinite(t.x) || !std::isfinite(t.y)) throw InputError(path, where(line), "'vt': out of float range");
      out.uvs.push_back(t);
    } else if (key == "vn") {
      Vec3 n;
      for (int k = 0; k < 3; ++k) n[k] = float(number_at(path, line, size_t(1 + k), "3 normal components"));
      if (!is_finite(n)) throw InputError(path, where(line), "'vn': out of float range");
      // A zero normal (or one too small to normalise) says nothing: corners that use it get
      // computed normals instead (zero_normals marks it; the first is reported).
      const bool usable = normalize_direction(n);
      if (!usable && !warned_zero_normal) {
        log::warn(path + ":" + where(line) + ": 'vn' of zero length; faces using it get computed normals");
        warned_zero_normal = true;
      }
      zero_normals.push_back(!usable);
      out.normals.push_back(usable ? n : Vec3(0.f, 0.f, 1.f));
    } else if (key == "f" || key == "fo") {
      if (line.tokens.size() < 4)
        throw InputError(path, where(line),
                         "face with " + std::to_string(line.tokens.size() - 1) + " vertices (at least 3 needed)");
      polygon.clear();
      polygon_corners.clear();
      for (size_t i = 1; i < line.tokens.size(); ++i) {
        std::string_view ref = line.tokens[i];
        Imported::Corner c;
        std::string_view parts[3];
        int np = 0;
        size_t s = 0;
        while (np < 3) {
          size_t slash = ref.find('/', s);
          parts[np++] = ref.substr(s, slash == std::string_view::npos ? std::string_view::npos : slash - s);
          if (slash == std::string_view::npos) break;
          s = slash + 1;
        }
        const size_t counts[3] = {out.positions.size(), out.uvs.size(), out.normals.size()};
        const char* names[3] = {"vertex", "texture coordinate", "normal"};
        const char* plurals[3] = {"vertices", "texture coordinates", "normals"};
        int64_t resolved[3] = {-1, -1, -1};
        for (int k = 0; k < np; ++k) {
          if (parts[k].empty()) {
            if (k == 0)
              throw InputError(path, where(line), "face vertex '" + std::string(ref) + "' has no position index");
            continue;
          }
          int64_t v;
          auto [end, ec] = std::from_chars(parts[k].data(), parts[k].data() + parts[k].size(), v);
          if (ec != std::errc() || end != parts[k].data() + parts[k].size())
            throw InputError(path, where(line),
                             "face vertex '" + std::string(ref) + "': expected v, v/vt, v//vn or v/vt/vn");
          int64_t idx = v > 0 ? v - 1 : int64_t(counts[k]) + v;  // negative: relative to the end
          if (v == 0 || idx < 0 || idx >= int64_t(counts[k]))
            throw InputError(path, where(line),
                             std::string(names[k]) + " index " + std::to_string(v) + " is out of range (" +
                                 std::to_string(counts[k]) + " " + (counts[k] == 1 ? names[k] : plurals[k]) +
                                 " defined so far)");
          resolved[k] = idx;
        }
        c.p = uint32_t(resolved[0]);
        c.uv = int32_t(resolved[1]);
        c.n = resolved[2] >= 0 && !zero_normals[size_t(resolved[2])] ? int32_t(resolved[2]) : -1;
        polygon.push_back(out.positions[c.p]);
        polygon_corners.push_back(c);
      }
      if (!have_object) set_object(file_stem(path));
      if (!have_material) {
        use_default_material();
        have_material = true;
      }
      if (polygon.size() > kMaxFaceVertices)
        throw InputError(path, where(line),
                         "face with " + std::to_string(polygon.size()) + " vertices (at most " +
                             std::to_string(kMaxFaceVertices) + "; split it into smaller polygons)");
      if (!triangulate(polygon, triangles, budget))
        throw InputError(path, where(line),
                         "face with " + std::to_string(polygon.size()) +
                             " vertices is too complex to triangulate (split it into smaller polygons)");
      for (const auto& tri : triangles) {
        for (int k : tri) out.corners.push_back(polygon_corners[size_t(k)]);
        out.tri_object.push_back(object);
        out.tri_material.push_back(material);
      }
    } else if (key == "o" || key == "g") {
      std::string name = key == "o" ? line.rest() : "";
      if (key == "g")  // several group names: one object named by all of them
        for (size_t i = 1; i < line.tokens.size(); ++i) name += (i > 1 ? " " : "") + std::string(line.tokens[i]);
      if (name.empty()) name = file_stem(path);
      check_name(name, path, where(line), "'" + std::string(key) + "'");
      set_object(name);
    } else if (key == "mtllib") {
      if (line.tokens.size() < 2) throw InputError(path, where(line), "'mtllib': expected a file name");
      // One name with spaces, or several names.
      std::vector<std::string> files;
      auto library_file = [&](const std::string& name) {
        check_name(name, path, where(line), "'mtllib' file name");
        return resolve_reference(path, name, options.allow_outside_files, path, where(line), "material library");
      };
      std::error_code ec;
      if (std::string whole = absolute_near(path, line.rest()); fs::is_regular_file(whole, ec))
        files.push_back(library_file(line.rest()));
      else
        for (size_t i = 1; i < line.tokens.size(); ++i) files.push_back(library_file(std::string(line.tokens[i])));
      for (const std::string& f : files) {
        if (!fs::is_regular_file(f, ec)) throw InputError(path, where(line), "material library '" + f + "' not found");
        library_files.push_back(f);
        out.inputs.push_back(f);
        for (MtlMaterial& m : parse_mtl(f, options, path)) library.emplace(m.name, std::move(m));  // first wins
      }
    } else if (key == "usemtl") {
      std::string name = line.rest();
      if (name.empty()) throw InputError(path, where(line), "'usemtl': expected a material name");
      check_name(name, path, where(line), "'usemtl'");
      auto it = library.find(name);
      if (it == library.end()) {
        std::string libs;
        for (const std::string& f : library_files) libs += (libs.empty() ? "" : ", ") + f;
        throw InputError(path, where(line),
                         "material '" + name + "' is not defined" +
                             (libs.empty() ? std::string(" (no 'mtllib' before this line)") : " in " + libs));
      }
      auto [slot, added] = material_slot.emplace(name, uint32_t(out.materials.size()));
      if (added) {
        const MtlMaterial& m = it->second;
        for (const auto& [tex, tex_line] : {std::pair{&m.map_kd, m.map_kd_line}, std::pair{&m.map_ks, m.map_ks_line},
                                            std::pair{&m.bump, m.bump_line}, std::pair{&m.norm, m.norm_line}})
          if (!tex->empty()) {
            std::error_code ec;
            if (!fs::is_regular_file(*tex, ec))
              throw InputError(m.file, "line " + std::to_string(tex_line), "texture '" + *tex + "' not found");
            out.inputs.push_back(*tex);
          }
        out.materials.push_back({name, mtl_shade_tree(m)});
      }
      material = slot->second;
      have_material = true;
    }
    // Everything else (s, l, p, vp, curves, ...) does not make triangles.
  });
  return out;
}

}  // namespace nytr::mesh
