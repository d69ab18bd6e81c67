// nytr-info's printers of the global-illumination files: .nyp photon maps and .nyi irradiance caches.
#include <cstdio>

#include "core/math.h"
#include "info_tool.h"
#include "irradiance/nyi.h"
#include "photons/nyp.h"

namespace nytr::tools {
namespace {

std::string vec3(const Vec3& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%.6g, %.6g, %.6g)", v.x, v.y, v.z);
  return buf;
}

void print_map(std::ostream& out, const char* name, const photons::PhotonTree& t, uint64_t emitted) {
  Bounds3 b;
  Color power(0.f);
  int max_bounces = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    b.extend(t[i].position());
    power += t[i].flux();
    max_bounces = std::max(max_bounces, t[i].bounces());
  }
  out << "  " << name << ": " << t.size() << " photons from " << emitted << " emitted paths";
  if (t.size())
    out << ", bounds " << vec3(b.lo) << " - " << vec3(b.hi) << ", total power " << vec3(power) << " W, up to "
        << max_bounces << " bounces";
  out << "\n";
}

}  // namespace

void print_photon_info(const std::string& path, std::ostream& out, const InfoOptions& options) {
  photons::PhotonMapFile f = photons::PhotonMapFile::open(path);
  out << path << ": nytr photon map (.nyp) version " << f.version() << ", " << f.file_size() << " bytes\n";
  print_map(out, "global map ", f.global(), f.info().emitted_global);
  print_map(out, "caustic map", f.caustic(), f.info().emitted_caustic);
  if (f.irradiance().size() || !f.info().irradiance.is_null()) {
    Color sum(0.f);
    for (size_t i = 0; i < f.irradiance().size(); ++i) sum += f.irradiance()[i].flux();
    out << "  irradiance records: " << f.irradiance().size() << " (Christensen 1999; " << f.info().irradiance.dump()
        << ")";
    if (f.irradiance().size()) out << ", mean irradiance " << vec3(sum / float(f.irradiance().size())) << " W/m2";
    out << "\n";
  }
  out << "  scene:     " << f.info().scene << " (key " << f.info().scene_key << ")\n";
  out << "  settings:  " << f.info().settings.dump() << "\n";
  out << "  made by:   " << f.info().tool_version << "\n";
  if (options.sections) out << "  layout:    left-balanced kd-trees in heap order, 40-byte photons, queried in place\n";
}

void print_irradiance_info(const std::string& path, std::ostream& out, const InfoOptions& options) {
  irradiance::CacheFile f = irradiance::CacheFile::open(path);
  out << path << ": nytr irradiance cache (.nyi) version " << f.version() << ", " << f.file_size() << " bytes\n";
  Bounds3 b;
  float rmin = kInfinity, rmax = 0.f;
  Color sum(0.f);
  for (size_t i = 0; i < f.size(); ++i) {
    const irradiance::Record& r = f.records()[i];
    b.extend(r.position());
    rmin = std::min(rmin, r.radius);
    rmax = std::max(rmax, r.radius);
    sum += r.irradiance();
  }
  out << "  records:   " << f.size() << "\n";
  if (f.size()) {
    out << "  bounds:    " << vec3(b.lo) << " - " << vec3(b.hi) << "\n";
    out << "  radius:    " << rmin << " - " << rmax << "\n";
    out << "  mean E:    " << vec3(sum / float(f.size())) << " W/m^2 (indirect)\n";
  }
  out << "  scene:     " << f.info().scene << " (key " << f.info().scene_key << ")\n";
  out << "  settings:  " << f.info().settings.dump() << "\n";
  out << "  made by:   " << f.info().tool_version << "\n";
  if (options.sections) out << "  layout:    112-byte records (position, normal, E, radius, gradients)\n";
}

}  // namespace nytr::tools
