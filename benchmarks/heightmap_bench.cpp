// heightmap_bench [SIZE] [RAYS] [--no-mesh | --nyh-only] [--tile-level L] — the heightmap intersector against the same
// DEM as an Embree grid primitive (RTC_GEOMETRY_TYPE_GRID) and as an Embree triangle mesh, in one run.
//
// A synthetic SIZE x SIZE DEM (default 8193², 10 m spacing, ridged sines + value noise, 1% no-data
// in the .nyh only: the grid and mesh have no holes) is written as a .nyh in $TMPDIR. For each
// representation the program reports the resident-memory growth of the process while loading and
// building it (bytes per height sample), the build time, and rays/s of RAYS primary rays from a
// perspective camera looking over the terrain plus one sun shadow ray (elevation 25°) per primary
// hit, traced on all hardware threads. Figures go to stdout.
#include <embree3/rtcore.h>
#include <malloc.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "heightmap/nyh.h"
#include "intersect/heightmap.h"
#include "intersect/intersector.h"

using namespace nytr;
using Clock = std::chrono::steady_clock;

namespace {

double rss_bytes() {
  std::ifstream f("/proc/self/statm");
  long pages = 0, resident = 0;
  f >> pages >> resident;
  return double(resident) * double(sysconf(_SC_PAGESIZE));
}
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

float hash01(uint32_t x, uint32_t y) {
  uint32_t h = x * 0x8da6b343u ^ y * 0xd8163841u;
  h ^= h >> 13;
  h *= 0x85ebca6bu;
  h ^= h >> 16;
  return float(h & 0xffffff) / float(0x1000000);
}

float terrain(uint32_t x, uint32_t y, uint32_t n) {
  const float u = float(x) / float(n), v = float(y) / float(n);
  float z = 0, amp = 800, f = 3;
  for (int o = 0; o < 6; ++o, amp *= 0.45f, f *= 2.1f)
    z += amp * (1 - std::fabs(std::sin(f * u * 6.283f + o) * std::cos(f * v * 5.1f + 2 * o)));
  return z + 3.f * hash01(x, y);
}

// Camera and sun shared by every representation.
struct Workload {
  Vec3 eye, forward, right, up, sun;
  uint32_t res;
};

struct Result {
  double rays_per_s = 0, primary_hits = 0, shadowed = 0;
  double rays_per_cpu_s = 0;  // per second of the tracing threads' own CPU time: steadier on a loaded machine
};

Result trace(const std::function<bool(const intersect::Ray&, intersect::Hit&)>& intersect,
             const std::function<bool(const intersect::Ray&)>& occluded, const Workload& w) {
  std::atomic<uint32_t> next_row{0};
  std::atomic<uint64_t> rays{0}, hits{0}, shadowed{0}, cpu_ns{0};
  auto worker = [&] {
    timespec c0{}, c1{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
    uint64_t r = 0, h = 0, s = 0;
    for (uint32_t row; (row = next_row++) < w.res;) {
      for (uint32_t col = 0; col < w.res; ++col) {
        const float px = (col + 0.5f) / w.res * 2 - 1, py = (row + 0.5f) / w.res * 2 - 1;
        intersect::Ray ray{w.eye, glm::normalize(w.forward + px * w.right + py * w.up)};
        intersect::Hit hit;
        ++r;
        if (!intersect(ray, hit)) continue;
        ++h;
        const Vec3 p = ray.o + hit.t * ray.d;
        intersect::Ray shadow{p + Vec3(0, 0, 0.05f), w.sun, 1e-3f, kInfinity};
        ++r;
        s += occluded(shadow);
      }
    }
    rays += r;
    hits += h;
    shadowed += s;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
    cpu_ns += uint64_t((c1.tv_sec - c0.tv_sec) * 1000000000ll + (c1.tv_nsec - c0.tv_nsec));
  };
  const unsigned n = std::max(1u, std::thread::hardware_concurrency());
  auto t0 = Clock::now();
  std::vector<std::thread> pool;
  for (unsigned i = 0; i < n; ++i) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  const double dt = seconds_since(t0);
  return {double(rays) / dt, double(hits), double(shadowed), double(rays) / (double(cpu_ns) * 1e-9)};
}

struct Raw {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~Raw() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
  bool intersect(const intersect::Ray& r, intersect::Hit& h) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh{};
    rh.ray.org_x = r.o.x, rh.ray.org_y = r.o.y, rh.ray.org_z = r.o.z;
    rh.ray.dir_x = r.d.x, rh.ray.dir_y = r.d.y, rh.ray.dir_z = r.d.z;
    rh.ray.tnear = r.tmin, rh.ray.tfar = r.tmax, rh.ray.mask = ~0u;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    h.t = rh.ray.tfar;
    return true;
  }
  bool occluded(const intersect::Ray& r) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay ray{};
    ray.org_x = r.o.x, ray.org_y = r.o.y, ray.org_z = r.o.z;
    ray.dir_x = r.d.x, ray.dir_y = r.d.y, ray.dir_z = r.d.z;
    ray.tnear = r.tmin, ray.tfar = r.tmax, ray.mask = ~0u;
    rtcOccluded1(scene, &ctx, &ray);
    return ray.tfar < 0;
  }
};

void report(const char* name, double mem, double samples, double build, const Result& r, double ref_rate) {
  std::printf(
      "%-22s %8.2f B/sample  build %7.2f s  %8.3f Mrays/s  (%.2fx grid)  %8.3f Mrays/cpu-s  hits %.0f shadowed %.0f\n",
      name, mem / samples, build, r.rays_per_s / 1e6, ref_rate > 0 ? r.rays_per_s / ref_rate : 1.0,
      r.rays_per_cpu_s / 1e6, r.primary_hits, r.shadowed);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  uint32_t n = 8193, rays = 1u << 20;
  bool mesh = true, grid = true;
  int tile_level = -1;
  int pos = 0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--no-mesh") == 0)
      mesh = false;
    else if (std::strcmp(argv[i], "--nyh-only") == 0)
      mesh = grid = false;
    else if (std::strcmp(argv[i], "--tile-level") == 0 && i + 1 < argc)
      tile_level = std::atoi(argv[++i]);
    else if (pos++ == 0)
      n = uint32_t(std::atoi(argv[i]));
    else
      rays = uint32_t(std::atoi(argv[i]));
  }
  const double samples = double(n) * n;
  const float spacing = 10.f;
  const std::string path =
      (std::filesystem::temp_directory_path() / ("heightmap_bench_" + std::to_string(getpid()) + ".nyh")).string();
  std::printf("DEM %u x %u (%.1f M samples), %u primary rays + sun shadow rays, %u threads\n", n, n, samples / 1e6,
              rays, std::thread::hardware_concurrency());
  {
    auto t0 = Clock::now();
    heightmap::HeightmapData d;
    d.width = d.height = n;
    d.heights.resize(uint64_t(n) * n);
    d.nodata.assign(heightmap::mask_bytes(uint64_t(n) * n), 0);
    for (uint32_t y = 0; y < n; ++y)
      for (uint32_t x = 0; x < n; ++x) {
        d.heights[uint64_t(y) * n + x] = terrain(x, y, n);
        if (hash01(x / 7, y / 7) < 0.01f) heightmap::set_nodata(d.nodata, uint64_t(y) * n + x);
      }
    d.geo.spacing_x_m = d.geo.spacing_y_m = spacing;
    heightmap::write_heightmap(path, d);
    std::printf("wrote %s in %.1f s (%.2f bytes/sample on disk)\n", path.c_str(), seconds_since(t0),
                double(std::filesystem::file_size(path)) / samples);
  }
  malloc_trim(0);

  const float ext = spacing * float(n - 1);
  Workload w;
  w.res = uint32_t(std::sqrt(double(rays)));
  w.eye = Vec3(-0.1f * ext, -0.1f * ext, 0.3f * ext);
  const Vec3 look(0.5f * ext, 0.5f * ext, 0.f);
  w.forward = glm::normalize(look - w.eye);
  w.right = glm::normalize(glm::cross(w.forward, Vec3(0, 0, 1))) * 0.6f;
  w.up = glm::cross(w.right, w.forward);
  w.sun = glm::normalize(Vec3(std::cos(3.1f) * std::cos(0.436f), std::sin(3.1f) * std::cos(0.436f), std::sin(0.436f)));

  double grid_rate = 0;
  Result nyh_result;
  double nyh_mem = 0, nyh_build = 0;
  {  // .nyh through the intersector
    malloc_trim(0);
    const double rss0 = rss_bytes();
    auto t0 = Clock::now();
    heightmap::HeightmapFile file = heightmap::HeightmapFile::open(path);
    const double open_s = seconds_since(t0);
    intersect::HeightField hf = intersect::HeightField::from_file(file);
    if (tile_level > 0) hf.tile_level = uint32_t(tile_level);
    intersect::EmbreeScene scene;
    scene.add_instance(intersect::HeightfieldGeometry::add_to(scene, hf), Mat4(1.f));
    scene.commit();
    nyh_build = seconds_since(t0);
    nyh_mem = rss_bytes() - rss0;
    std::printf("nyh: open + validate %.2f s, Embree BVH over tiles %.2f s\n", open_s, nyh_build - open_s);
    nyh_result = trace([&](const intersect::Ray& r, intersect::Hit& h) { return scene.intersect(r, h); },
                       [&](const intersect::Ray& r) { return scene.occluded(r); }, w);
    nyh_mem = std::max(nyh_mem, rss_bytes() - rss0);
  }
  std::filesystem::remove(path);
  malloc_trim(0);

  if (!grid) report("nyh (min-max mipmap)", nyh_mem, samples, nyh_build, nyh_result, 0);
  // The same surface as an Embree grid: float3 vertices, 257-vertex grid tiles sharing borders.
  if (grid) {
    const double rss0 = rss_bytes();
    auto t0 = Clock::now();
    Raw raw;
    raw.device = rtcNewDevice("");
    raw.scene = rtcNewScene(raw.device);
    RTCGeometry g = rtcNewGeometry(raw.device, RTC_GEOMETRY_TYPE_GRID);
    float* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, uint64_t(n) * n));
    for (uint32_t y = 0; y < n; ++y)
      for (uint32_t x = 0; x < n; ++x) {
        float* p = v + 3 * (uint64_t(y) * n + x);
        p[0] = float(x) * spacing;
        p[1] = float(y) * spacing;
        p[2] = terrain(x, y, n);
      }
    const uint32_t T = 256, tiles = (n - 1 + T - 1) / T;
    RTCGrid* grids = static_cast<RTCGrid*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_GRID, 0, RTC_FORMAT_GRID, sizeof(RTCGrid), uint64_t(tiles) * tiles));
    for (uint32_t j = 0; j < tiles; ++j)
      for (uint32_t i = 0; i < tiles; ++i) {
        RTCGrid& gr = grids[j * tiles + i];
        gr.startVertexID = j * T * n + i * T;
        gr.stride = n;
        gr.width = uint16_t(std::min(T, n - 1 - i * T) + 1);
        gr.height = uint16_t(std::min(T, n - 1 - j * T) + 1);
      }
    rtcCommitGeometry(g);
    rtcAttachGeometry(raw.scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(raw.scene);
    const double build = seconds_since(t0);
    double mem = rss_bytes() - rss0;
    Result r = trace([&](const intersect::Ray& ray, intersect::Hit& h) { return raw.intersect(ray, h); },
                     [&](const intersect::Ray& ray) { return raw.occluded(ray); }, w);
    grid_rate = r.rays_per_s;
    mem = std::max(mem, rss_bytes() - rss0);
    report("nyh (min-max mipmap)", nyh_mem, samples, nyh_build, nyh_result, grid_rate);
    report("Embree grid", mem, samples, build, r, grid_rate);
  }
  malloc_trim(0);

  if (mesh) {  // and as a triangle mesh, split like the .nyh cells
    const double rss0 = rss_bytes();
    auto t0 = Clock::now();
    Raw raw;
    raw.device = rtcNewDevice("");
    raw.scene = rtcNewScene(raw.device);
    RTCGeometry g = rtcNewGeometry(raw.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    float* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, uint64_t(n) * n + 1));
    for (uint32_t y = 0; y < n; ++y)
      for (uint32_t x = 0; x < n; ++x) {
        float* p = v + 3 * (uint64_t(y) * n + x);
        p[0] = float(x) * spacing;
        p[1] = float(y) * spacing;
        p[2] = terrain(x, y, n);
      }
    const uint64_t cells = uint64_t(n - 1) * (n - 1);
    uint32_t* idx =
        static_cast<uint32_t*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, 2 * cells));
    for (uint32_t y = 0; y + 1 < n; ++y)
      for (uint32_t x = 0; x + 1 < n; ++x) {
        uint32_t* t = idx + 6 * (uint64_t(y) * (n - 1) + x);
        const uint32_t p00 = y * n + x, p10 = p00 + 1, p01 = p00 + n, p11 = p01 + 1;
        t[0] = p00, t[1] = p10, t[2] = p11, t[3] = p00, t[4] = p11, t[5] = p01;
      }
    rtcCommitGeometry(g);
    rtcAttachGeometry(raw.scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(raw.scene);
    const double build = seconds_since(t0);
    double mem = rss_bytes() - rss0;
    Result r = trace([&](const intersect::Ray& ray, intersect::Hit& h) { return raw.intersect(ray, h); },
                     [&](const intersect::Ray& ray) { return raw.occluded(ray); }, w);
    mem = std::max(mem, rss_bytes() - rss0);
    report("Embree triangle mesh", mem, samples, build, r, grid_rate);
  }
  return 0;
}
