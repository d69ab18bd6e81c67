#include "geotiff.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>

#include "core/error.h"
#include "core/file.h"
#include "film/film.h"
#include "heightmap/nyh.h"
#include "imageio/imageio.h"
#include "intersect/heightmap.h"
#include "world/world.h"

namespace nytr::tools {

GeoTiffPlan plan_geotiff(const world::World& w) {
  const world::Camera& cam = w.camera;
  if (!cam.orthographic)
    throw UsageError(
        "--geotiff needs an orthographic top-down camera (camera.type \"orthographic\"), not a perspective one");
  const world::Instance* inst = nullptr;
  int count = 0;
  for (const world::Instance& i : w.instances)
    if (i.heightfield) {
      inst = &i;
      ++count;
    }
  if (count != 1)
    throw UsageError("--geotiff needs exactly one heightmap (.nyh) object in the scene, found " +
                     std::to_string(count));
  size_t index = 0;
  while (w.heightfields[index].get() != inst->heightfield) ++index;
  const heightmap::HeightmapFile& hm = *w.heightmap_files[index];
  const heightmap::Georeference& g = hm.georeference();
  if (g.crs_wkt.empty())
    throw UsageError("--geotiff: " + hm.path() +
                     " has no CRS (it was made from an image, or from points without --crs): nothing to georeference");
  // The camera in the heightmap's own frame (x east, y north, z up), in double precision from the
  // scene's values (the renderer's float camera agrees to float precision).
  const scene::CameraDesc& cd = w.desc.camera;
  const glm::dvec3 position(cd.position), forward = glm::normalize(glm::dvec3(cd.look_at) - position);
  const glm::dvec3 cam_right = glm::normalize(glm::cross(forward, glm::dvec3(cd.up))),
                   cam_up = glm::cross(cam_right, forward);
  const glm::dmat4 to_local = glm::inverse(glm::dmat4(inst->to_world));
  const glm::dmat3 r(to_local);
  const glm::dvec3 f = glm::normalize(r * forward), right = glm::normalize(r * cam_right),
                   up = glm::normalize(r * cam_up);
  const double tol = 1e-5;  // radians, about 2 arc seconds
  if (glm::length(f - glm::dvec3(0, 0, -1)) > tol)
    throw UsageError("--geotiff needs the camera to look straight down onto the heightmap (its -z); it looks along (" +
                     std::to_string(f.x) + ", " + std::to_string(f.y) + ", " + std::to_string(f.z) +
                     ") in the heightmap's frame");
  if (glm::length(up - glm::dvec3(0, 1, 0)) > tol || glm::length(right - glm::dvec3(1, 0, 0)) > tol)
    throw UsageError(
        "--geotiff needs north up in the image: camera.up along the heightmap's +y (north), so east is to the right");
  // Film position (pixels) -> local metres -> CRS units.
  const double half_h = 0.5 * double(cd.ortho_height), aspect = double(cam.width) / double(cam.height);
  auto crs = [&](double fx, double fy) {
    const double nx = 2.0 * fx / cam.width - 1.0, ny = 1.0 - 2.0 * fy / cam.height;
    const glm::dvec3 world = position + cam_right * (nx * half_h * aspect) + cam_up * (ny * half_h);
    const glm::dvec3 p = glm::dvec3(to_local * glm::dvec4(world, 1.0));
    return glm::dvec2(g.origin_x + p.x / g.spacing_x_m * g.step_x, g.origin_y + p.y / g.spacing_y_m * g.step_y);
  };
  const glm::dvec2 c00 = crs(0, 0), c10 = crs(cam.width, 0), c01 = crs(0, cam.height);
  GeoTiffPlan plan;
  plan.geotransform = {c00.x, (c10.x - c00.x) / cam.width, 0.0, c00.y, 0.0, (c01.y - c00.y) / cam.height};
  plan.crs_wkt = g.crs_wkt;
  plan.heightmap = hm.path();
  return plan;
}

void write_geotiff(const std::string& path, const film::ExrImage& img, const GeoTiffPlan& plan) {
  const int w = img.width, h = img.height;
  const char* names[4] = {"R", "G", "B", "A"};
  std::vector<std::vector<uint8_t>> bands(4, std::vector<uint8_t>(size_t(w) * size_t(h)));
  for (int b = 0; b < 4; ++b) {
    auto it = img.channels.find(names[b]);
    if (it == img.channels.end()) throw OutputError(path, std::string("the render has no channel ") + names[b]);
    for (size_t i = 0; i < bands[b].size(); ++i)
      bands[b][i] =
          b < 3 ? film::srgb8(it->second[i]) : uint8_t(std::lround(std::clamp(it->second[i], 0.f, 1.f) * 255.f));
  }
  AtomicOutput out(path);
  std::string error;
  if (!imageio::backend().write_geotiff(out.temp_path(), w, h,
                                        {bands[0].data(), bands[1].data(), bands[2].data(), bands[3].data()},
                                        plan.geotransform, plan.crs_wkt, "nytr-render", &error))
    throw OutputError(path, error.find("CRS") != std::string::npos ? error + " (from " + plan.heightmap + ")" : error);
  out.commit();
}

}  // namespace nytr::tools
