#include "effector/cached.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <memory>
#include <set>
#include <thread>

#include "core/error.h"
#include "core/file.h"
#include "core/json.h"
#include "core/parallel.h"
#include "core/tool.h"
#include "effector/filter.h"
#include "effector/through_specular.h"
#include "film/film.h"
#include "pbs/node.h"

namespace nytr::effector {

// Both walks keep a visited set: the tree comes from a frame's header as well as from the scene, so
// a cycle of effect inputs must end the walk, and a node shared by many paths is expanded once.
nlohmann::json physical_part(const nlohmann::json& tree) {
  if (!tree.is_object() || !tree.contains("nodes") || !tree["nodes"].is_object() || !tree.contains("output") ||
      !tree["output"].is_string())
    return tree;
  const nlohmann::json& nodes = tree["nodes"];
  auto is_effect = [&](const std::string& name) {
    const nlohmann::json& n = nodes[name];
    const pbs::NodeSpec* spec = n.contains("type") && n["type"].is_string() ? pbs::find_node_spec(n["type"]) : nullptr;
    return spec && spec->kind == pbs::NodeKind::effector;
  };
  std::string root = tree["output"];
  std::set<std::string> chain = {root};
  while (nodes.contains(root) && is_effect(root) && nodes[root].contains("input") && nodes[root]["input"].is_string()) {
    std::string next = nodes[root]["input"];
    if (!chain.insert(next).second) break;  // a cycle of effect nodes: stop where it closes
    root = next;
  }
  nlohmann::json out = nlohmann::json::object();
  std::set<std::string> seen = {root};
  std::vector<std::string> pending = {root};
  while (!pending.empty()) {
    std::string n = pending.back();
    pending.pop_back();
    if (!nodes.contains(n)) continue;
    out[n] = nodes[n];
    for (const auto& [param, v] : nodes[n].items())
      if (param != "type" && v.is_string() && nodes.contains(v.get<std::string>()) && seen.insert(v).second)
        pending.push_back(v);
  }
  return nlohmann::json{{"nodes", out}, {"output", root}};
}

namespace {

// The parts of a scene document that decide the physical image: everything but the effect nodes
// and the sampling settings.
nlohmann::json physical_identity(const nlohmann::json& document) {
  nlohmann::json id = document;
  id.erase("integrator");
  id.erase("seed");
  if (id.contains("film") && id["film"].is_object()) {
    id["film"].erase("spp");
    id["film"].erase("effect_channels");
  }
  if (id.contains("materials") && id["materials"].is_object())
    for (auto& [name, tree] : id["materials"].items()) tree = physical_part(tree);
  return id;
}

}  // namespace

LightBreakdown breakdown_from_frame(const film::EffectFrame& f, size_t i, const std::vector<int>& group_of) {
  const film::EffectPixel& p = f.pixels[i];
  LightBreakdown b;
  b.direct_diffuse = film::EffectFrame::color(p.fx[0]);
  b.direct_specular = film::EffectFrame::color(p.fx[1]);
  b.indirect_diffuse = film::EffectFrame::color(p.fx[2]);
  b.indirect_specular = film::EffectFrame::color(p.fx[3]);
  b.unshadowed_direct = film::EffectFrame::color(p.fx[4]);
  b.albedo = film::EffectFrame::color(p.fx[5]);
  b.emission = film::EffectFrame::color(p.emission);
  b.group_count = int(std::min(group_of.size(), size_t(kMaxLightGroups)));
  for (int g = 0; g < b.group_count; ++g) b.group[size_t(g)] = f.group(i, size_t(group_of[size_t(g)]));
  return b;
}

void check_programs_for_frame(const EffectScene& scene) {
  for (const EffectProgram& p : scene.programs)
    if (!p.textures.empty())
      throw InputError(scene.world->desc.file, "/materials/" + p.material,
                       "texture-valued effect parameters need the surface uv, which a path C frame (cached or "
                       "live) does not hold (use path A, or constant colours)");
}

std::vector<int> frame_groups(const world::World& w, const film::EffectFrame& f) {
  std::vector<int> out;
  for (const std::string& g : w.light_group_names) {
    auto it = std::find(f.light_groups.begin(), f.light_groups.end(), g);
    out.push_back(it == f.light_groups.end() ? -1 : int(it - f.light_groups.begin()));
  }
  return out;
}

namespace {

// A frame holds finite values (depth may be +inf where nothing was hit); a NaN or an infinity of a
// hand-edited or corrupted frame is refused before it reaches the effected image. What is wrong
// with pixel i, or null.
const char* bad_value(const film::EffectFrame& frame, size_t i) {
  auto bad_half = [](uint16_t h) { return (h & 0x7c00u) == 0x7c00u; };
  const film::EffectPixel& p = frame.pixels[i];
  for (float v : {p.rgb[0], p.rgb[1], p.rgb[2], p.alpha})
    if (!std::isfinite(v)) return "R G B A are not finite";
  for (float v : {p.P[0], p.P[1], p.P[2]})
    if (!std::isfinite(v)) return "P is not finite";
  if (std::isnan(p.depth)) return "depth.Z is NaN";
  for (uint16_t h : p.N)
    if (bad_half(h)) return "N is not finite";
  for (uint16_t h : p.emission)
    if (bad_half(h)) return "emission is not finite";
  for (const auto& layer : p.fx)
    for (uint16_t h : layer)
      if (bad_half(h)) return "an fx.* layer is not finite";
  const size_t G3 = 3 * frame.light_groups.size();
  for (size_t k = 0; k < G3 && i * G3 + k < frame.groups.size(); ++k)
    if (bad_half(frame.groups[i * G3 + k])) return "a light.* group is not finite";
  return nullptr;
}

// The first bad pixel of each band of rows (parallel_chunks' chunks of kRows rows), found while the
// band is read for something else; throw_first() refuses the frame at the first in pixel order.
class ValueCheck {
 public:
  static constexpr int kRows = 16;
  ValueCheck(const film::EffectFrame& frame, const std::string* path)
      : frame_(frame), path_(path), first_(path ? size_t(frame.height + kRows - 1) / kRows : 0, kNone) {}
  bool on() const { return path_ != nullptr; }
  // Pixel i, in the band of rows starting at y0 (call in pixel order within a band).
  void pixel(int y0, size_t i) {
    size_t& f = first_[size_t(y0 / kRows)];
    if (f == kNone && bad_value(frame_, i)) f = i;
  }
  void throw_first() const {
    for (size_t i : first_)
      if (i != kNone)
        throw InputError(*path_,
                         "pixel (" + std::to_string(i % size_t(frame_.width)) + ", " +
                             std::to_string(i / size_t(frame_.width)) + ")",
                         bad_value(frame_, i));
  }

 private:
  static constexpr size_t kNone = ~size_t(0);
  const film::EffectFrame& frame_;
  const std::string* path_;
  std::vector<size_t> first_;
};

}  // namespace

void check_frame_values(const film::EffectFrame& frame, const std::string& frame_path, int threads) {
  ValueCheck check(frame, &frame_path);
  const size_t W = size_t(frame.width);
  parallel_chunks(frame.height, ValueCheck::kRows, threads, [&](int y0, int y1) {
    for (size_t i = size_t(y0) * W; i < size_t(y1) * W; ++i) check.pixel(y0, i);
  });
  check.throw_first();
}

void check_frame(const EffectScene& scene, const film::EffectFrame& frame, const std::string& frame_path) {
  check_frame_values(frame, frame_path);
  check_frame_header(scene, frame, frame_path);
}

void check_frame_header(const EffectScene& scene, const film::EffectFrame& frame, const std::string& frame_path) {
  const world::World& w = *scene.world;
  auto attr = frame.attributes.find("nytr/scene_json");
  if (attr == frame.attributes.end())
    throw InputError(frame_path, "header", "not a nytr-render frame (no nytr/scene_json attribute)");
  nlohmann::json doc;
  try {
    doc = parse_json(attr->second, frame_path + ":header nytr/scene_json");
  } catch (const InputError& e) {
    throw InputError(frame_path, "header nytr/scene_json", std::string("not valid JSON (") + e.what() + ")");
  }
  nlohmann::json a = physical_identity(doc), b = physical_identity(w.desc.document);
  if (a != b) {
    std::string what;
    for (auto it = b.begin(); it != b.end(); ++it)
      if (!a.contains(it.key()) || a[it.key()] != it.value()) what += (what.empty() ? "" : ", ") + it.key();
    for (auto it = a.begin(); it != a.end(); ++it)
      if (!b.contains(it.key())) what += (what.empty() ? "" : ", ") + it.key();
    throw InputError(frame_path, "header nytr/scene_json",
                     "rendered from a different scene than " + w.desc.file + " (differs in: " + what +
                         "); re-render it or use path A");
  }
  if (frame.width != w.desc.film.width || frame.height != w.desc.film.height)
    throw InputError(frame_path, "",
                     "is " + std::to_string(frame.width) + "x" + std::to_string(frame.height) + ", the scene " +
                         std::to_string(w.desc.film.width) + "x" + std::to_string(w.desc.film.height));
  check_programs_for_frame(scene);
  bool effects = false;
  for (const EffectProgram& p : scene.programs) effects = effects || p.has_effects();
  if (effects && !frame.has_breakdown)
    throw InputError(frame_path, std::string("channel ") + film::kEffectLayers[0] + ".R",
                     "missing: the effect nodes read it (render the frame with --set film.effect_channels=true)");
  std::vector<int> groups = frame_groups(w, frame);
  for (size_t g = 0; g < groups.size(); ++g)
    if (groups[g] < 0) throw InputError(frame_path, "channel light." + w.light_group_names[g] + ".R", "missing");
}

BigScratch<float> apply_to_frame(const EffectScene& scene, const film::EffectFrame& f, int spp, int threads,
                                 const std::vector<SpecularReplacement>* replaced, const std::string* check_values_of) {
  const world::World& w = *scene.world;
  const int W = f.width, H = f.height;
  GBuffer g;
  g.width = W;
  g.height = H;
  const size_t n = size_t(W) * size_t(H);
  g.depth.resize(n);
  g.N.resize(n);
  g.object_id.resize(n);
  g.material_id.resize(n);
  BigScratch<float> alpha(n);
  // The outline's guides out of the records, the values checked on the way (the frame's one full
  // read before the shading pass).
  ValueCheck check(f, check_values_of);
  parallel_chunks(H, ValueCheck::kRows, threads, [&](int y0, int y1) {
    for (size_t i = size_t(y0) * size_t(W); i < size_t(y1) * size_t(W); ++i) {
      const film::EffectPixel& p = f.pixels[i];
      g.depth[i] = p.depth;
      g.N[i] = Vec3(film::half_to_float(p.N[0]), film::half_to_float(p.N[1]), film::half_to_float(p.N[2]));
      g.object_id[i] = p.object_id;
      g.material_id[i] = p.material_id;
      alpha[i] = p.alpha;
      if (check.on()) check.pixel(y0, i);
    }
  });
  check.throw_first();
  std::vector<const OutlineParams*> outline_of(scene.programs.size(), nullptr);
  for (size_t m = 0; m < scene.programs.size(); ++m)
    if (scene.programs[m].outline) outline_of[m] = &*scene.programs[m].outline;
  const OutlineInk ink = outline_ink(g, std::span<const float>(alpha.data(), n), outline_of, threads);
  const std::vector<int> groups = frame_groups(w, f);
  BigScratch<float> rgba(n * 4);  // every value written below
  auto shade_rows = [&](int y0, int y1) {
    // The first replacement at or after this band.
    const SpecularReplacement* next = nullptr;
    const SpecularReplacement* end = nullptr;
    if (replaced) {
      end = replaced->data() + replaced->size();
      next = std::lower_bound(replaced->data(), end, uint32_t(size_t(y0) * size_t(W)),
                              [](const SpecularReplacement& r, uint32_t i) { return r.pixel < i; });
    }
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < W; ++x) {
        const size_t i = size_t(y) * size_t(W) + size_t(x);
        const film::EffectPixel& p = f.pixels[i];
        Color L = f.rgb(i);
        const uint32_t m = p.material_id;
        if (next != end && next->pixel == i) {
          L = Color(next->r, next->g, next->b);
          ++next;
        } else if (m < scene.programs.size() && !scene.programs[m].nodes.empty()) {
          const EffectProgram& prog = scene.programs[m];
          const LightBreakdown b = breakdown_from_frame(f, i, groups);
          const Vec3 P(p.P[0], p.P[1], p.P[2]);
          EffectPoint pt;
          pt.sp.P = P;
          const float len = glm::length(g.N[i]);
          pt.sp.N = len > 0.f ? g.N[i] / len : Vec3(0, 0, 1);
          pt.wo = w.camera.orthographic ? -w.camera.forward : glm::normalize(w.camera.position - P);
          pt.sp.wo = pt.wo;
          pt.sp.object_id = p.object_id;
          // One breakdown per pixel: only screen-space effects differ between positions in it.
          const int n = prog.screen_space() ? spp : 1;
          Color sum(0.f);
          for (int s = 0; s < n; ++s) {
            pt.film = Vec2(float(x), float(y)) + sample_offset(s);
            sum += prog.evaluate(&b, pt);
          }
          L = sum / float(n);
        }
        if (ink.weight[i] > 0.f) L = L * (1.f - ink.weight[i]) + ink.color[i];
        float* o = &rgba[i * 4];
        o[0] = L.r;
        o[1] = L.g;
        o[2] = L.b;
        o[3] = p.alpha;
      }
  };
  // Rows are independent and each pixel's arithmetic is the same on any thread.
  parallel_chunks(H, 16, threads, shade_rows);
  return rgba;
}

void write_effect_frame(const EffectScene& scene, std::span<const float> rgba, const std::string& exr_path,
                        const std::string& png_path, int spp, const std::vector<film::Film::Attribute>& attributes) {
  const world::World& w = *scene.world;
  std::vector<film::Film::Attribute> header = attributes;
  for (film::Film::Attribute a : std::vector<film::Film::Attribute>{
           {"nytr/version", version_string()},
           {"nytr/scene", w.desc.file},
           {"nytr/scene_hash", w.desc.source_hash},
           {"nytr/scene_json", w.desc.document.dump()},
           {"nytr/spp", spp},
           {"nytr/light_groups", nlohmann::json(w.light_group_names).dump()},
           {"nytr/object_names", nlohmann::json(w.object_names).dump()},
           {"nytr/material_names", nlohmann::json(w.material_names).dump()},
       })
    header.push_back(std::move(a));
  const int W = w.desc.film.width, H = w.desc.film.height;
  // Both files are written under temporary names and renamed into place together at the end; the
  // PNG is encoded while OpenEXR compresses.
  AtomicOutput exr(exr_path);
  std::unique_ptr<AtomicOutput> png;
  if (!png_path.empty()) png = std::make_unique<AtomicOutput>(png_path);
  std::exception_ptr png_error;
  std::thread png_thread;
  if (png)
    png_thread = std::thread([&] {
      try {
        film::write_rgba_png(png->temp_path(), W, H, rgba);
      } catch (...) {
        png_error = std::current_exception();
      }
    });
  try {
    film::write_rgba_exr(exr.temp_path(), W, H, rgba, header);
  } catch (...) {
    if (png_thread.joinable()) png_thread.join();
    throw;
  }
  if (png_thread.joinable()) png_thread.join();
  if (png_error) std::rethrow_exception(png_error);
  exr.commit();
  if (png) png->commit();
}

CachedStats cached_to_files(const EffectScene& scene, const std::string& frame_path, const std::string& exr_path,
                            const std::string& png_path, int spp, int threads, const FilterOptions* filter) {
  AtomicOutput exr_probe(exr_path);
  std::unique_ptr<AtomicOutput> png_probe;
  if (!png_path.empty()) png_probe = std::make_unique<AtomicOutput>(png_path);
  CachedStats stats;
  auto t0 = std::chrono::steady_clock::now();
  film::EffectFrame frame = film::read_effect_frame(frame_path);
  // The values are checked in apply_to_frame's first pass, unless the filter reads them first.
  check_frame_header(scene, frame, frame_path);
  if (filter) check_frame_values(frame, frame_path, threads);
  auto tf = std::chrono::steady_clock::now();
  if (filter) filter_frame(frame, *filter, threads);
  auto t1 = std::chrono::steady_clock::now();
  stats.filter_seconds = filter ? std::chrono::duration<double>(t1 - tf).count() : 0.0;
  const BigScratch<float> rgba = apply_to_frame(scene, frame, spp, threads, nullptr, filter ? nullptr : &frame_path);
  auto t2 = std::chrono::steady_clock::now();
  stats.read_seconds = std::chrono::duration<double>(tf - t0).count();
  stats.effect_seconds = std::chrono::duration<double>(t2 - t1).count();
  write_effect_frame(scene, rgba, exr_path, png_path, spp,
                     {{"nytr/renderer", std::string("nytr-effect (path C: cached)")},
                      {"nytr/frame", frame_path},
                      {"nytr/read_seconds", stats.read_seconds},
                      {"nytr/filter", std::string(filter ? "a-trous" : "none")},
                      {"nytr/effect_seconds", stats.effect_seconds}});
  stats.write_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count();
  return stats;
}

}  // namespace nytr::effector
