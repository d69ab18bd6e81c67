// integrators/registry.cpp — the integrators nytr-render knows, their settings, and the wire form
// of the tile statistics.
#include <algorithm>
#include <cstdio>

#include "core/error.h"
#include "film/film.h"
#include "integrators/bdpt/bdpt.h"
#include "integrators/catalogue.h"
#include "integrators/integrator.h"
#include "integrators/irrcache/irradiance_cache.h"
#include "integrators/lt/light_tracer.h"
#include "integrators/photon/photon_map.h"
#include "integrators/pt/path_tracer.h"
#include "integrators/sppm/sppm.h"
#include "integrators/whitted/whitted.h"
#include "integrators/wire.h"
#include "scene/params.h"
#include "scene/scene.h"

namespace nytr::integrators {

const std::vector<SettingDoc>& common_settings() {
  static const std::vector<SettingDoc> docs = {
      {"type", "string", "pt", "the integrator (nytr-render --list integrators)"},
      {"max_depth", "int", "1024", "most scattering events on a path (a safety limit: Russian roulette ends paths)"},
      {"rr_depth", "int", "2", "bounces before Russian roulette starts"},
      {"clamp", "float", "0", "largest component of one contribution (0: no clamping, unbiased)"},
      {"filter", "string | object", "box",
       "pixel filter: box | triangle | gaussian | mitchell | blackman_harris, or {\"type\", \"radius\"} (pixels; "
       "defaults 0.5, 1, 1.5, 2, 2), by filter importance sampling"},
  };
  return docs;
}

const std::vector<IntegratorInfo>& integrator_registry() {
  static const std::vector<IntegratorInfo> registry = {
      {"pt",
       "unidirectional path tracing with next-event estimation, multiple importance sampling of BSDF and "
       "light samples (power heuristic) and Russian roulette",
       true, path_tracer_settings(), [](const scene::Params& p) { return make_path_tracer(p); },
       [](const world::World& w) { return make_path_tracer_query(w); }, true},
      {"lt",
       "light tracing: paths from the lights, each vertex connected to the camera and splatted (caustics seen "
       "directly; no camera paths beyond the primary hit, so what a perfect mirror or clear glass shows is missing)",
       false, light_tracer_settings(), [](const scene::Params& p) { return make_light_tracer(p); }, nullptr},
      {"bdpt",
       "bidirectional path tracing (Veach 1997): every connection of a camera and a light subpath, weighted by "
       "the power heuristic",
       true, bdpt_settings(), [](const scene::Params& p) { return make_bdpt(p); }, nullptr, true},
      {"whitted",
       "Whitted ray tracing: direct light from every light at each hit, perfect mirror and glass followed, "
       "no indirect diffuse light (biased, fast previews)",
       false, whitted_settings(), [](const scene::Params& p) { return make_whitted(p); }, nullptr},
      {"irrcache",
       "irradiance caching (Ward 1988, gradients of Ward & Heckbert 1992): direct light by light sampling, "
       "diffuse indirect light from integrator.indirect.file (a .nyi) or baked before the image, glossy and "
       "specular lobes by recursion",
       false,
       {{"indirect", "object", "{}", "the irradiance cache: {\"file\": \"cache.nyi\"}, or its bake settings"}},
       [](const scene::Params& p) {
         (void)p.get_json("indirect");  // read by the integrator when it attaches to the world
         return std::make_unique<irrcache::IrradianceCacheIntegrator>();
       },
       nullptr,
       true,
       false},
      {"photon_map",
       "photon mapping (Jensen 1996): direct light by light sampling, caustics from the caustic map, indirect "
       "diffuse light by final gathering over the global map (integrator.photons: a .nyp, or shot before the "
       "image), glossy and specular lobes by recursion",
       false,
       {{"photons", "string", "", "a .nyp made by nytr-photons for this scene (none: shot before the image)"},
        {"gather_rays", "int", "", "final-gather rays per hit"},
        {"k", "int", "", "photons per density estimate"},
        {"max_radius", "number", "", "largest search radius (scene units)"},
        {"density_filter", "string", "cone", "density-estimation kernel: cone or box"},
        {"precomputed_irradiance", "bool", "false",
         "answer diffuse gather hits from irradiance precomputed at photon positions (Christensen 1999)"},
        {"irradiance_stride", "int", "4", "precomputed_irradiance: every n-th global photon gets a record"},
        {"global_photons", "int", "", "global photons to shoot when no file is given"},
        {"caustic_photons", "int", "", "caustic photons to shoot when no file is given"}},
       [](const scene::Params& p) {
         // Read by the integrator when it attaches to the world (integrators/photon).
         for (const char* k : {"photons", "gather_rays", "k", "max_radius", "density_filter", "precomputed_irradiance",
                               "irradiance_stride", "global_photons", "caustic_photons"})
           (void)p.get_json(k);
         return std::make_unique<photon::PhotonMapIntegrator>();
       },
       nullptr,
       false,
       false},
      {"sppm",
       "stochastic progressive photon mapping (Hachisuka & Jensen 2009): per pass, camera paths through "
       "specular lobes to their first non-specular hit (direct light there by light sampling, the direct-lighting "
       "module), then a photon pass whose photons after their first bounce are gathered at those points within "
       "radii that shrink with alpha; consistent (the error falls to 0 as passes grow), the same bits for any "
       "thread count",
       false, sppm::sppm_settings(), [](const scene::Params& p) { return sppm::make_sppm(p); }, nullptr, false, false},
  };
  return registry;
}

std::unique_ptr<RadianceQuery> Integrator::radiance_query(const world::World& world) const {
  (void)world;
  return nullptr;
}

std::vector<uint8_t> Integrator::run_pass_task(const world::World& world, uint32_t task) const {
  (void)world;
  throw RuntimeError(name() + ": no preparation pass has task " + std::to_string(task));
}

void Integrator::finish_pass(const world::World& world, std::vector<std::vector<uint8_t>> results, int threads) {
  (void)world;
  (void)results;
  (void)threads;
  throw RuntimeError(name() + ": no preparation pass to finish");
}

void Integrator::restore_prepared_state(const world::World& world, const uint8_t* data, size_t size) {
  (void)world;
  (void)data;
  if (size != 0)
    throw RuntimeError(name() + ": prepared state of " + std::to_string(size) +
                       " bytes for an integrator that keeps none");
}

std::string integrator_names() {
  std::string s;
  for (const IntegratorInfo& i : integrator_registry()) s += (s.empty() ? "" : ", ") + i.name;
  return s;
}

const IntegratorInfo& integrator_info(const std::string& name) {
  for (const IntegratorInfo& i : integrator_registry())
    if (i.name == name) return i;
  throw UsageError("unknown integrator '" + name + "'; valid integrators: " + integrator_names());
}

std::unique_ptr<Integrator> configure(const scene::SceneDesc& desc) {
  scene::Params p = scene::integrator_params(desc);
  // The shared keys again, through this Params, so that they count as read here.
  scene::parse_integrator(p);
  const std::string type = desc.integrator.type;
  auto it = std::find_if(integrator_registry().begin(), integrator_registry().end(),
                         [&](const IntegratorInfo& i) { return i.name == type; });
  if (it == integrator_registry().end())
    p.fail("type", "unknown integrator '" + type + "'; valid integrators: " + integrator_names());
  // The registry's names with a property, "a, b, c".
  auto names_with = [](bool IntegratorInfo::*property) {
    std::string names;
    for (const IntegratorInfo& i : integrator_registry())
      if (i.*property) names += (names.empty() ? "" : ", ") + i.name;
    return names;
  };
  if (desc.film.effect_channels && !it->breakdown) {
    const std::string with = names_with(&IntegratorInfo::breakdown);
    p.fail("type", "the " + type +
                       " integrator does not write the light breakdown that film.effect_channels asks for "
                       "(the fx.* channels the effector reads); integrators that do: " +
                       with);
  }
  if (!desc.light_groups.empty() && !it->light_groups) {
    const std::string with = names_with(&IntegratorInfo::light_groups);
    p.fail("type", "the " + type +
                       " integrator's light-group layers would miss the light of its photon or cache "
                       "estimates (the scene has light_groups); integrators whose layers sum to the beauty: " +
                       with);
  }
  std::unique_ptr<Integrator> integrator = it->make(p);
  p.report_unused();
  return integrator;
}

std::unique_ptr<RadianceQuery> make_radiance_query(const world::World& world, const std::string& name) {
  const IntegratorInfo& i = integrator_info(name);
  if (!i.query) throw UsageError("integrator '" + name + "' does not answer radiance queries");
  return i.query(world);
}

std::string list_integrators_text() {
  std::string s;
  for (const IntegratorInfo& i : integrator_registry()) {
    char line[32];
    std::snprintf(line, sizeof line, "%-8s ", i.name.c_str());
    s += line + i.doc + "\n";
  }
  return s;
}

std::string describe_integrator_text(const std::string& name) {
  const IntegratorInfo& i = integrator_info(name);
  std::string s = i.name + " — " + i.doc + "\n" + (i.unbiased ? "unbiased" : "biased") +
                  (i.query ? "; answers radiance queries" : "") +
                  (i.breakdown ? "; writes the light breakdown (film.effect_channels)" : "") +
                  (i.light_groups ? "" : "; no light groups (their layers would miss light)") +
                  "\n\nSettings (scene \"integrator\" object):\n";
  auto add = [&](const SettingDoc& d) {
    s += "  " + d.key + " (" + d.type + ", default " + d.default_value + "): " + d.doc + "\n";
  };
  for (const SettingDoc& d : common_settings()) add(d);
  for (const SettingDoc& d : i.settings) add(d);
  return s;
}

Catalogue integrator_catalogue() {
  auto has = [](const std::string& name) {
    for (const IntegratorInfo& i : integrator_registry())
      if (i.name == name) return true;
    return false;
  };
  return {"integrators", "an integrator", list_integrators_text, has, describe_integrator_text};
}

// ---- RadianceEstimate ----

void RadianceEstimate::add_sample(const Color& sample_L, const Color& sample_emission, const Color& sample_direct,
                                  const Color& sample_indirect, const film::EffectSample& fx,
                                  const std::vector<Color>& sample_groups) {
  L += sample_L;
  emission += sample_emission;
  direct += sample_direct;
  indirect += sample_indirect;
  direct_diffuse += fx.direct_diffuse;
  direct_specular += fx.direct_specular;
  indirect_diffuse += fx.indirect_diffuse;
  indirect_specular += fx.indirect_specular;
  unshadowed += fx.unshadowed;
  diffuse_albedo += fx.diffuse_albedo;
  for (size_t g = 0; g < groups.size() && g < sample_groups.size(); ++g) groups[g] += sample_groups[g];
}

void RadianceEstimate::divide(uint32_t samples) {
  if (samples == 0) return;
  const float inv = 1.f / float(samples);
  for (Color* c : {&L, &emission, &direct, &indirect, &direct_diffuse, &direct_specular, &indirect_diffuse,
                   &indirect_specular, &unshadowed, &diffuse_albedo})
    *c *= inv;
  for (Color& g : groups) g *= inv;
}

// ---- TileStats ----

namespace {
constexpr char kStatsMagic[4] = {'N', 'Y', 'T', 'S'};
constexpr uint32_t kStatsVersion = 1;
}  // namespace

TileStats& TileStats::operator+=(const TileStats& o) {
  camera_samples += o.camera_samples;
  rays += o.rays;
  light_paths += o.light_paths;
  nonfinite += o.nonfinite;
  return *this;
}

std::vector<uint8_t> TileStats::serialize() const {
  wire::Writer w;
  w.put_bytes(kStatsMagic, 4);
  w.put(kStatsVersion);
  w.put(camera_samples);
  w.put(rays);
  w.put(light_paths);
  w.put(nonfinite);
  w.finish();
  return std::move(w.bytes);
}

TileStats TileStats::deserialize(const uint8_t* data, size_t size) {
  wire::Reader r(data, size, "tile stats", kStatsMagic);
  if (r.get<uint32_t>("version") != kStatsVersion) r.fail("unsupported tile stats version");
  TileStats s;
  s.camera_samples = r.get<uint64_t>("camera_samples");
  s.rays = r.get<uint64_t>("rays");
  s.light_paths = r.get<uint64_t>("light_paths");
  s.nonfinite = r.get<uint64_t>("nonfinite");
  r.expect_end();
  return s;
}

}  // namespace nytr::integrators
