#include "render_tool.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/file.h"
#include "core/json.h"
#include "core/log.h"
#include "core/tool.h"
#include "effector/effect_render.h"
#include "effector/effects.h"
#include "film/film.h"
#include "geometry/nyg.h"
#include "geotiff.h"
#include "integrators/integrator.h"
#include "pbs/texture.h"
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
    if (!(fov >= 1e-3f && fov <= 179.f))
      throw UsageError("--fov must be within [0.001, 179] degrees, got " + std::to_string(fov));
    float radius = 0.5f * glm::length(e);
    if (!(radius > 0.f) || !std::isfinite(radius))
      throw InputError(cmd.input, "",
                       "the geometry's bounds are a single point (or not finite): no camera can frame it; give "
                       "--camera-pos and --camera-look");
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

// Adds every string of `j` that names an existing regular file (relative to `base_dir`) to `out`.
void collect_file_references(const json& j, const std::string& base_dir, std::vector<std::string>& out) {
  std::vector<const json*> todo = {&j};
  while (!todo.empty() && out.size() < 65536) {
    const json* v = todo.back();
    todo.pop_back();
    if (v->is_structured()) {
      for (const json& c : *v) todo.push_back(&c);
    } else if (v->is_string()) {
      const std::string& s = v->get_ref<const std::string&>();
      std::error_code ec;
      if (!s.empty() && s.size() < 4096 && std::filesystem::is_regular_file(resolve_path(base_dir, s), ec))
        out.push_back(resolve_path(base_dir, s));
    }
  }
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
    doc = read_json_file(cmd.input);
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
    parse_size_option(*cmd.size, "--size", 65536, &w, &h);  // the film's limit
    sets.push_back("film.width=" + std::to_string(w));
    sets.push_back("film.height=" + std::to_string(h));
  }
  if (cmd.spp) sets.push_back("film.spp=" + std::to_string(*cmd.spp));
  if (cmd.seed) sets.push_back("seed=" + std::to_string(*cmd.seed));
  if (cmd.integrator) sets.push_back("integrator.type=" + json(*cmd.integrator).dump());
  for (const std::string& s : cmd.sets) sets.push_back(s);
  for (const std::string& s : sets) scene::apply_override(doc, s);
  src.document_json = doc.dump();
  src.inputs = {cmd.input};
  collect_file_references(doc, src.base_dir, src.inputs);
  return src;
}

int run_render(const RenderCommand& cmd) {
  check_output_extension(cmd.output, {"exr"});
  check_output_not_input(cmd.output, {cmd.input});
  auto t0 = std::chrono::steady_clock::now();
  SceneSource src = scene_source(cmd);
  check_output_not_input(cmd.output, src.inputs);
  if (!cmd.geotiff.empty()) check_output_not_input(cmd.geotiff, src.inputs);
  scene::SceneDesc desc = scene::parse_scene(json::parse(src.document_json), src.file, src.base_dir);
  // An unknown integrator named in the scene file is bad input (exit 3 at its JSON path); one given
  // with --integrator is a usage error.
  if (!cmd.integrator) {
    bool known = false;
    for (const auto& i : integrators::integrator_registry()) known = known || i.name == desc.integrator.type;
    if (!known)
      throw InputError(
          src.file, "/integrator/type",
          "unknown integrator '" + desc.integrator.type + "'; valid integrators: " + integrators::integrator_names());
  }
  // Path B renders the light of materials that end in effect nodes; nytr-effect applies the effects.
  // Their effect nodes are checked now, as nytr-effect checks them, so that a path-C frame is not
  // rendered for a scene nytr-effect then refuses (issue 16, class 13).
  std::vector<std::string> groups;
  for (const auto& [group, members] : desc.light_groups) groups.push_back(group);
  if (!desc.light_groups.empty()) groups.push_back("default");
  for (const auto& [name, graph] : effector::split_effect_materials(desc)) {
    (void)effector::compile_effects(graph, groups, pbs::TextureFiles::shared());
    log::info("material '" + name + "': its effect nodes (output '" + graph.output +
              "') are left to nytr-effect; rendering the light-integration node beneath them");
  }
  std::string png;
  if (!cmd.no_preview) {
    std::filesystem::path p(cmd.output);
    png = (p.parent_path() / (p.stem().string() + ".png")).string();
  }
  check_output_not_input(png, src.inputs);  // the preview beside the output
  if (!cmd.geotiff.empty() && file_extension(cmd.geotiff) != "tif" && file_extension(cmd.geotiff) != "tiff")
    throw UsageError("--geotiff must name a .tif file (got '" + cmd.geotiff + "')");
  {
    // Fail on an unwritable output before loading anything heavy.
    AtomicOutput probe(cmd.output);
    if (!cmd.geotiff.empty()) AtomicOutput geotiff_probe(cmd.geotiff);
  }
  TerminalProgress load_progress("loading");
  auto world = world::build_world(std::move(desc), load_progress.fn());
  load_progress.finish();
  std::optional<GeoTiffPlan> geotiff;
  if (!cmd.geotiff.empty()) geotiff = plan_geotiff(*world);  // refuses before anything is rendered
  double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  render::RenderOptions opts;
  opts.threads = cmd.threads;
  opts.tile_size = cmd.tile_size;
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
