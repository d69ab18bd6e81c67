#include "photons_tool.h"

#include <chrono>
#include <cstdio>

#include "core/error.h"
#include "core/file.h"
#include "core/log.h"
#include "core/progress.h"
#include "effector/effect_render.h"
#include "integrators/irrcache/irradiance_cache.h"
#include "integrators/photon/photon_map.h"
#include "photons/nyp.h"
#include "scene/scene.h"
#include "scene/source.h"

namespace nytr::tools {

int run_photons(const PhotonsCommand& cmd) {
  if (file_extension(cmd.output) != "nyp") throw UsageError("-o must name a .nyp file (got '" + cmd.output + "')");
  if (file_extension(cmd.input) != "json") throw UsageError("input '" + cmd.input + "' must be a scene (.json)");
  auto t0 = std::chrono::steady_clock::now();
  scene::SourceOptions rc;
  rc.input = cmd.input;
  rc.sets = cmd.sets;
  rc.seed = cmd.seed;
  scene::SceneSource src = scene::scene_source(rc);
  nlohmann::json doc = nlohmann::json::parse(src.document_json);
  scene::SceneDesc desc = scene::parse_scene(doc, src.file, src.base_dir);
  // Materials that end in effect nodes: their light-integration part, as nytr-render renders them
  // (the effects do not change the light, so the same file serves every re-tune of them).
  (void)effector::split_effect_materials(desc);
  integrators::photon::ShootSettings s;
  if (cmd.photons) s.global_photons = *cmd.photons;
  if (cmd.caustic_photons) s.caustic_photons = *cmd.caustic_photons;
  { AtomicOutput probe(cmd.output); }
  TerminalProgress load_progress("loading");
  auto world = world::build_world(std::move(desc), load_progress.fn());
  load_progress.finish();
  if (world->lights.size() == 0) throw InputError(cmd.input, "/lights", "the scene has no lights: no photons to shoot");
  TerminalProgress progress("shooting");
  std::vector<photons::Photon> global, caustic;
  integrators::photon::ShootStats st;
  integrators::photon::shoot(*world, s, cmd.threads, &global, &caustic, &st, progress.fn(), cmd.cluster);
  progress.finish();
  photons::PhotonMapInfo info;
  info.scene = cmd.input;
  info.scene_key = integrators::irrcache::scene_key(*world);
  info.settings = s.to_json();
  info.settings["seed"] = world->desc.seed;
  info.emitted_global = st.emitted_global;
  info.emitted_caustic = st.emitted_caustic;
  std::vector<photons::Photon> records;
  double records_seconds = 0;
  if (cmd.irradiance) {
    // The settings photon_map reads from the scene's integrator block, so that it finds them equal.
    const nlohmann::json& d = world->desc.document;
    const bool pm = d.contains("integrator") && d["integrator"].is_object() &&
                    d["integrator"].value("type", std::string()) == "photon_map";
    const integrators::photon::PhotonMapSettings ps = integrators::photon::parse_photon_map_settings(
        pm ? d["integrator"] : nlohmann::json(), world->desc.file, "/integrator");
    const float radius = integrators::photon::default_max_radius(*world, ps.max_radius);
    auto r0 = std::chrono::steady_clock::now();
    const photons::PhotonTree tree(global.data(), global.size());
    records = integrators::photon::precompute_irradiance(*world, tree, ps.irradiance_stride, ps.k, radius, ps.cone,
                                                         cmd.threads);
    records_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
    info.irradiance = integrators::photon::irradiance_settings_json(ps, radius);
  }
  photons::write_photon_map(cmd.output, global, caustic, info, records);
  if (cmd.irradiance)
    log::info(std::to_string(records.size()) + " irradiance records in " + std::to_string(records_seconds) + " s");
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  char line[320];
  std::snprintf(line, sizeof line,
                "%zu global photons (%llu paths), %zu caustic photons (%llu paths), %.2f Mrays: shoot %.3f s "
                "(%.0f photons/s), total %.3f s",
                global.size(), static_cast<unsigned long long>(st.emitted_global), caustic.size(),
                static_cast<unsigned long long>(st.emitted_caustic), double(st.rays) * 1e-6, st.seconds,
                double(global.size() + caustic.size()) / std::max(1e-9, st.seconds), total);
  log::info(line);
  return 0;
}

}  // namespace nytr::tools
