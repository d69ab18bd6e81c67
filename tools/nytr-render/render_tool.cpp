#include "render_tool.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/file.h"
#include "core/log.h"
#include "effector/effect_render.h"
#include "film/film.h"
#include "geometry/nyg.h"
#include "geotiff.h"
#include "integrators/integrator.h"
#include "render/render.h"
#include "scene/params.h"
#include "scene/scene.h"

namespace nytr::tools {

using json = nlohmann::json;

namespace {

json vec(const Vec3& v) { return json::array({v.x, v.y, v.z}); }

// The quick form: one .nyg with its own materials, camera from the flags or framing the bounds.
json quick_document(const RenderCommand& cmd) {
  json doc;
  doc["objects"] = json::array({json{{"geometry", std::filesystem::absolute(cmd.input).string()}}});
  json cam;
  if (!cmd.camera_pos || !cmd.camera_look) {
    auto g = geometry::GeometryFile::open(cmd.input);
    Bounds3 b = g.bounds();
    Vec3 c = b.center(), e = b.extent();
    float fov = cmd.fov.value_or(40.f);
    float radius = 0.5f * glm::length(e);
    float dist = radius / std::sin(glm::radians(fov) * 0.5f);
    cam["position"] = vec(cmd.camera_pos.value_or(c - Vec3(0.f, 0.f, dist + 0.5f * e.z)));
    cam["look_at"] = vec(cmd.camera_look.value_or(c));
  } else {
    cam["position"] = vec(*cmd.camera_pos);
    cam["look_at"] = vec(*cmd.camera_look);
  }
  doc["camera"] = cam;
  doc["film"] = json::object();
  return doc;
}

}  // namespace

SceneSource scene_source(const RenderCommand& cmd) {
  SceneSource src;
  src.file = cmd.input;
  src.base_dir = parent_directory(cmd.input);
  std::string ext = file_extension(cmd.input);
  json doc;
  if (ext == "nyg") {
    doc = quick_document(cmd);
  } else if (ext == "json") {
    doc = scene::parse_json_text(read_file_text(cmd.input), cmd.input);
    if (!doc.is_object()) throw InputError(cmd.input, "/", "a scene file must be a JSON object");
  } else {
    throw UsageError("input '" + cmd.input + "' must be a scene (.json) or a geometry file (.nyg)");
  }
  std::vector<std::string> sets;
  if (cmd.camera_pos) sets.push_back("camera.position=" + vec(*cmd.camera_pos).dump());
  if (cmd.camera_look) sets.push_back("camera.look_at=" + vec(*cmd.camera_look).dump());
  if (cmd.camera_up) sets.push_back("camera.up=" + vec(*cmd.camera_up).dump());
  if (cmd.fov) sets.push_back("camera.fov=" + json(*cmd.fov).dump());
  if (cmd.size) {
    int w = 0, h = 0;
    char extra = 0;
    if (std::sscanf(cmd.size->c_str(), "%dx%d%c", &w, &h, &extra) != 2 || w <= 0 || h <= 0)
      throw UsageError("--size expects WxH with positive integers, got '" + *cmd.size + "'");
    sets.push_back("film.width=" + std::to_string(w));
    sets.push_back("film.height=" + std::to_string(h));
  }
  if (cmd.spp) sets.push_back("film.spp=" + std::to_string(*cmd.spp));
  if (cmd.seed) sets.push_back("seed=" + std::to_string(*cmd.seed));
  if (cmd.integrator) sets.push_back("integrator.type=" + json(*cmd.integrator).dump());
  for (const std::string& s : cmd.sets) sets.push_back(s);
  for (const std::string& s : sets) scene::apply_override(doc, s);
  src.document_json = doc.dump();
  return src;
}

int run_render(const RenderCommand& cmd) {
  if (file_extension(cmd.output) != "exr") throw UsageError("-o must name an .exr file (got '" + cmd.output + "')");
  auto t0 = std::chrono::steady_clock::now();
  SceneSource src = scene_source(cmd);
  scene::SceneDesc desc = scene::parse_scene(json::parse(src.document_json), src.file, src.base_dir);
  // Path B renders the light of materials that end in effect nodes; nytr-effect applies the effects.
  for (const auto& [name, graph] : effector::split_effect_materials(desc))
    log::info("material '" + name + "': its effect nodes (output '" + graph.output +
              "') are left to nytr-effect; rendering the light-integration node beneath them");
  std::string png;
  if (!cmd.no_preview) {
    std::filesystem::path p(cmd.output);
    png = (p.parent_path() / (p.stem().string() + ".png")).string();
  }
  if (!cmd.geotiff.empty() && file_extension(cmd.geotiff) != "tif" && file_extension(cmd.geotiff) != "tiff")
    throw UsageError("--geotiff must name a .tif file (got '" + cmd.geotiff + "')");
  {
    // Fail on an unwritable output before loading anything heavy.
    AtomicOutput probe(cmd.output);
    if (!cmd.geotiff.empty()) AtomicOutput geotiff_probe(cmd.geotiff);
  }
  // The integrator from its settings: bad ones fail here, before any geometry is loaded.
  std::shared_ptr<integrators::Integrator> integrator = integrators::configure(desc);
  TerminalProgress load_progress("loading");
  auto world = world::build_world(std::move(desc), load_progress.fn());
  load_progress.finish();
  std::optional<GeoTiffPlan> geotiff;
  if (!cmd.geotiff.empty()) geotiff = plan_geotiff(*world);  // refuses before anything is rendered
  double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  render::RenderOptions opts;
  opts.threads = cmd.threads;
  opts.tile_size = cmd.tile_size;
  opts.integrator = integrator;
  TerminalProgress progress("rendering");
  render::RenderStats s = render::render_to_files(*world, cmd.output, png, opts, progress.fn(), load_s);
  progress.finish();
  if (geotiff) write_geotiff(cmd.geotiff, film::read_exr(cmd.output), *geotiff);
  char line[256];
  std::snprintf(line, sizeof line,
                "%dx%d, %d spp, %s, %d threads: render %.3f s (load %.3f s), %.3f Msamples/s, %.2f Mrays/s; "
                "cpu %.3f s, %.3f Msamples per cpu-second",
                world->desc.film.width, world->desc.film.height, world->desc.film.spp,
                world->desc.integrator.type.c_str(), s.threads, s.render_seconds, load_s,
                double(s.camera_samples) / s.render_seconds * 1e-6, double(s.rays) / s.render_seconds * 1e-6,
                s.render_cpu_seconds, double(s.camera_samples) / std::max(1e-9, s.render_cpu_seconds) * 1e-6);
  log::info(line);
  return 0;
}

}  // namespace nytr::tools
