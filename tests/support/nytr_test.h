// tests/support/nytr_test.h — what the integration tests under tests/ share: running the real
// binaries, scratch directories, hand-built .nyg geometry, and per-pixel statistics over renders
// made with independent seeds (the source of every tolerance: STYLE.md, "Tests").
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "film/film.h"
#include "geometry/nyg.h"
#include "tool_run.h"

namespace nytr::test {

namespace fs = std::filesystem;

inline std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  ASSERT_TRUE(f.good()) << "cannot write " << path;
}

inline std::string source_dir() {
  const char* s = std::getenv("NYTR_SOURCE_DIR");
  return s ? s : NYTR_TEST_SOURCE_DIR;
}

// A fresh directory under the system temporary directory, removed by the destructor.
class ScratchDir {
 public:
  ScratchDir() {
    std::string templ = (fs::temp_directory_path() / "nytr-test-XXXXXX").string();
    char* p = mkdtemp(templ.data());
    if (!p) throw std::runtime_error("mkdtemp failed");
    path_ = p;
  }
  ~ScratchDir() {
    if (std::getenv("NYTR_KEEP")) return;
    std::error_code ec;
    fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

#ifdef NYTR_RENDER_BIN
inline ToolRun render(const std::vector<std::string>& args) { return run_tool(NYTR_RENDER_BIN, args); }
#endif
#ifdef NYTR_MESH_BIN
inline ToolRun mesh(const std::vector<std::string>& args) { return run_tool(NYTR_MESH_BIN, args); }
// The bundled Cornell box built with the real nytr-mesh into `path`.
inline void build_cornell(const std::string& path) {
  ToolRun r = mesh({"-q", source_dir() + "/pipelines/scenes/cornell-box/cornell-box.obj", "-o", path});
  ASSERT_EQ(r.code, 0) << r.err;
}
#endif

// ---- hand-built geometry ------------------------------------------------------------------------

inline std::string lambert_tree(double r, double g, double b) {
  std::ostringstream s;
  s.precision(17);
  s << R"({"nodes": {"d": {"type": "lambert", "color": [)" << r << ", " << g << ", " << b << R"(]}}, "output": "d"})";
  return s.str();
}

// A UV sphere (centre c, radius R; `rings` latitude bands x `segments` longitude) with smooth
// normals, counter-clockwise seen from outside, one object and one material.
inline geometry::MeshData uv_sphere(double cx, double cy, double cz, double R, int rings, int segments,
                                    const std::string& material_json) {
  geometry::MeshData m;
  const double pi = 3.14159265358979323846;
  for (int i = 0; i <= rings; ++i) {
    double theta = pi * i / rings;
    for (int j = 0; j <= segments; ++j) {
      double phi = 2.0 * pi * j / segments;
      double nx = std::sin(theta) * std::cos(phi), ny = std::cos(theta), nz = std::sin(theta) * std::sin(phi);
      if (i == 0 || i == rings) nx = nz = 0.0;
      m.positions.insert(m.positions.end(), {float(cx + R * nx), float(cy + R * ny), float(cz + R * nz)});
      m.normals.insert(m.normals.end(), {float(nx), float(ny), float(nz)});
      m.uvs.insert(m.uvs.end(), {float(double(j) / segments), float(double(i) / rings)});
    }
  }
  auto v = [&](int i, int j) { return uint32_t(i * (segments + 1) + j); };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      // (i, j) -> (i, j+1) -> (i+1, j+1): along +phi, then down; (d/dphi) x (d/dtheta) points out.
      if (i != 0) m.indices.insert(m.indices.end(), {v(i, j), v(i, j + 1), v(i + 1, j + 1)});
      if (i != rings - 1) m.indices.insert(m.indices.end(), {v(i, j), v(i + 1, j + 1), v(i + 1, j)});
    }
  size_t n = m.indices.size() / 3;
  m.triangle_object.assign(n, 0);
  m.triangle_material.assign(n, 0);
  m.object_names = {"sphere"};
  m.materials = {{"sphere_material", material_json}};
  m.source_path = "tests/support/nytr_test.h:uv_sphere";
  return m;
}

// The square [x0, x1] x [z0, z1] of the plane y = height: two triangles facing +y.
inline geometry::MeshData plane_y(double x0, double x1, double z0, double z1, double height,
                                  const std::string& material_json) {
  geometry::MeshData m;
  float y = float(height);
  m.positions = {float(x0), y, float(z0), float(x0), y, float(z1), float(x1), y, float(z1), float(x1), y, float(z0)};
  m.normals = {0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0};
  m.indices = {0, 1, 2, 0, 2, 3};
  m.triangle_object = {0, 0};
  m.triangle_material = {0, 0};
  m.object_names = {"plane"};
  m.materials = {{"plane_material", material_json}};
  m.source_path = "tests/support/nytr_test.h:plane_y";
  return m;
}

// ---- images and statistics ----------------------------------------------------------------------

inline const std::vector<float>& channel(const film::ExrImage& img, const std::string& name) {
  auto it = img.channels.find(name);
  if (it == img.channels.end()) throw std::runtime_error("EXR has no channel " + name);
  return it->second;
}

// Per-pixel mean and standard error of the mean of one channel over K renders with independent
// seeds: the sample standard deviation over the K values divided by sqrt(K).
struct SeedStats {
  int width = 0, height = 0, K = 0;
  std::vector<double> mean, stderr_;
};

inline SeedStats seed_stats(const std::vector<film::ExrImage>& imgs, const std::string& ch) {
  SeedStats s;
  s.K = int(imgs.size());
  s.width = imgs.at(0).width;
  s.height = imgs.at(0).height;
  size_t n = size_t(s.width) * size_t(s.height);
  s.mean.assign(n, 0.0);
  s.stderr_.assign(n, 0.0);
  for (const auto& im : imgs) {
    const auto& c = channel(im, ch);
    for (size_t i = 0; i < n; ++i) s.mean[i] += c[i];
  }
  for (size_t i = 0; i < n; ++i) s.mean[i] /= s.K;
  for (const auto& im : imgs) {
    const auto& c = channel(im, ch);
    for (size_t i = 0; i < n; ++i) s.stderr_[i] += (c[i] - s.mean[i]) * (c[i] - s.mean[i]);
  }
  for (size_t i = 0; i < n; ++i) s.stderr_[i] = std::sqrt(s.stderr_[i] / (s.K - 1) / s.K);
  return s;
}

// ---- Student's t: the distribution of (mean - truth) / (standard error estimated from K samples) --

// Regularised incomplete beta function I_x(a, b) (continued fraction, modified Lentz; Numerical
// Recipes 3rd ed. §6.4).
inline double incomplete_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  if (x > (a + 1) / (a + b + 2)) return 1 - incomplete_beta(b, a, 1 - x);
  double ln_front = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  const double tiny = 1e-300;
  double c = 1, d = 1 - (a + b) * x / (a + 1);
  d = 1 / (std::abs(d) < tiny ? tiny : d);
  double f = d;
  for (int m = 1; m < 500; ++m) {
    for (int k = 0; k < 2; ++k) {
      double num = k == 0 ? m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m))
                          : -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1));
      d = 1 + num * d;
      d = 1 / (std::abs(d) < tiny ? tiny : d);
      c = 1 + num / c;
      if (std::abs(c) < tiny) c = tiny;
      f *= c * d;
    }
    if (std::abs(c * d - 1) < 1e-14) break;
  }
  return std::exp(ln_front) * f / a;
}

// P(|T| > t) for Student's t with `dof` degrees of freedom.
inline double student_t_two_sided_p(double t, double dof) { return incomplete_beta(dof / 2, 0.5, dof / (dof + t * t)); }

// The t such that P(|T| > t) = p (bisection; p in (0, 1)).
inline double student_t_two_sided_quantile(double p, double dof) {
  double lo = 0, hi = 1e3;
  for (int i = 0; i < 200; ++i) {
    double mid = 0.5 * (lo + hi);
    (student_t_two_sided_p(mid, dof) > p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace nytr::test
