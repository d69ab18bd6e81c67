#include "irradiance_tool.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/file.h"
#include "core/log.h"
#include "core/progress.h"
#include "effector/effect_render.h"
#include "integrators/irrcache/irradiance_cache.h"
#include "irradiance/nyi.h"
#include "scene/scene.h"
#include "scene/source.h"

namespace nytr::tools {

int run_irradiance(const IrradianceCommand& cmd) {
  if (file_extension(cmd.output) != "nyi") throw UsageError("-o must name a .nyi file (got '" + cmd.output + "')");
  if (file_extension(cmd.input) != "json") throw UsageError("input '" + cmd.input + "' must be a scene (.json)");
  auto t0 = std::chrono::steady_clock::now();
  scene::SourceOptions rc;
  rc.input = cmd.input;
  rc.size = cmd.size;
  rc.sets = cmd.sets;
  scene::SceneSource src = scene::scene_source(rc);
  nlohmann::json doc = nlohmann::json::parse(src.document_json);
  // The command line's settings go into the integrator.indirect block: one place checks them all.
  nlohmann::json& block = doc["integrator"]["indirect"];
  if (block.is_null()) block = nlohmann::json::object();
  if (cmd.accuracy) block["accuracy"] = *cmd.accuracy;
  if (cmd.theta_samples) block["theta_samples"] = *cmd.theta_samples;
  if (cmd.estimator_samples) block["estimator_samples"] = *cmd.estimator_samples;
  if (cmd.estimator) block["estimator"] = *cmd.estimator;
  if (cmd.photons) {  // relative to where the tool runs, not to the scene
    block["photons"] = std::filesystem::absolute(*cmd.photons).string();
    if (!cmd.estimator) block["estimator"] = "photons";
  }
  if (block.contains("file")) block.erase("file");  // the cache being made, not one to read
  if (!doc["integrator"].contains("type")) doc["integrator"]["type"] = "irrcache";
  integrators::irrcache::CacheSettings settings =
      integrators::irrcache::parse_cache_settings(block, src.file, "/integrator/indirect");
  scene::SceneDesc desc = scene::parse_scene(doc, src.file, src.base_dir);
  // Materials that end in effect nodes: their light-integration part, as nytr-render renders them
  // (the effects do not change the light, so the same file serves every re-tune of them).
  (void)effector::split_effect_materials(desc);
  { AtomicOutput probe(cmd.output); }  // an unwritable output fails before the work
  TerminalProgress load_progress("loading");
  auto world = world::build_world(std::move(desc), load_progress.fn());
  load_progress.finish();
  TerminalProgress progress("baking");
  integrators::irrcache::BakeStats st;
  std::vector<irradiance::Record> records =
      integrators::irrcache::bake(*world, settings, cmd.threads, &st, progress.fn(), cmd.cluster);
  progress.finish();
  irradiance::CacheInfo info;
  info.scene = cmd.input;
  info.scene_key = integrators::irrcache::scene_key(*world);
  info.settings = settings.to_json();
  info.settings["width"] = world->desc.film.width;
  info.settings["height"] = world->desc.film.height;
  info.settings["seed"] = world->desc.seed;
  irradiance::write_cache(cmd.output, records, info);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  char line[256];
  std::snprintf(line, sizeof line,
                "%zu records in %d passes (%llu candidates), %.2f Mrays, estimator %s: bake %.3f s (%.1f records/s), "
                "total %.3f s",
                records.size(), st.passes, static_cast<unsigned long long>(st.candidates), double(st.rays) * 1e-6,
                settings.estimator.c_str(), st.seconds, double(records.size()) / std::max(1e-9, st.seconds), total);
  log::info(line);
  return 0;
}

}  // namespace nytr::tools
