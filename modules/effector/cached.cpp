#include "effector/cached.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "core/error.h"
#include "core/file.h"
#include "core/tool.h"
#include "film/film.h"
#include "pbs/node.h"

namespace nytr::effector {

namespace {

const std::vector<float>& need(const film::ExrImage& f, const std::string& name) {
  auto it = f.channels.find(name);
  if (it == f.channels.end()) throw RuntimeError("frame channel " + name + " missing");  // check_frame ran first
  return it->second;
}

// The physical part of a material tree (JSON): below the chain of effect nodes at the output, the
// nodes reachable through connections (string values naming nodes). Unconnected nodes drop out.
nlohmann::json physical_nodes(const nlohmann::json& tree) {
  if (!tree.is_object() || !tree.contains("nodes") || !tree["nodes"].is_object() || !tree.contains("output") ||
      !tree["output"].is_string())
    return tree;
  const nlohmann::json& nodes = tree["nodes"];
  auto kind_of = [&](const std::string& name) {
    const nlohmann::json& n = nodes[name];
    const pbs::NodeSpec* spec = n.contains("type") && n["type"].is_string() ? pbs::find_node_spec(n["type"]) : nullptr;
    return spec ? spec->kind : pbs::NodeKind::texture;
  };
  std::string root = tree["output"];
  while (nodes.contains(root) && kind_of(root) == pbs::NodeKind::effector && nodes[root].contains("input") &&
         nodes[root]["input"].is_string())
    root = nodes[root]["input"];
  nlohmann::json out = nlohmann::json::object();
  std::vector<std::string> pending = {root};
  while (!pending.empty()) {
    std::string n = pending.back();
    pending.pop_back();
    if (!nodes.contains(n) || out.contains(n)) continue;
    out[n] = nodes[n];
    for (const auto& [param, v] : nodes[n].items())
      if (param != "type" && v.is_string() && nodes.contains(v.get<std::string>())) pending.push_back(v);
  }
  return nlohmann::json{{"nodes", out}, {"output", root}};
}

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
    for (auto& [name, tree] : id["materials"].items()) tree = physical_nodes(tree);
  return id;
}

}  // namespace

namespace {

// An RGB layer's three channels, looked up once.
struct Layer {
  const float *r = nullptr, *g = nullptr, *b = nullptr;
  Layer() = default;
  Layer(const film::ExrImage& f, const std::string& name)
      : r(need(f, name + ".R").data()), g(need(f, name + ".G").data()), b(need(f, name + ".B").data()) {}
  Color at(size_t i) const { return Color(r[i], g[i], b[i]); }
};

struct BreakdownLayers {
  Layer dd, ds, id, is, emission, unshadowed, albedo;
  std::vector<Layer> groups;
  BreakdownLayers(const film::ExrImage& f, const std::vector<std::string>& group_names)
      : dd(f, "fx.direct_diffuse"), ds(f, "fx.direct_specular"), id(f, "fx.indirect_diffuse"),
        is(f, "fx.indirect_specular"), emission(f, "emission"), unshadowed(f, "fx.unshadowed"), albedo(f, "fx.albedo") {
    for (size_t g = 0; g < std::min(group_names.size(), size_t(kMaxLightGroups)); ++g)
      groups.emplace_back(f, "light." + group_names[g]);
  }
  LightBreakdown at(size_t i) const {
    LightBreakdown b;
    b.direct_diffuse = dd.at(i);
    b.direct_specular = ds.at(i);
    b.indirect_diffuse = id.at(i);
    b.indirect_specular = is.at(i);
    b.emission = emission.at(i);
    b.unshadowed_direct = unshadowed.at(i);
    b.albedo = albedo.at(i);
    b.group_count = int(groups.size());
    for (size_t g = 0; g < groups.size(); ++g) b.group[g] = groups[g].at(i);
    return b;
  }
};

}  // namespace

LightBreakdown breakdown_from_frame(const film::ExrImage& f, size_t i, const std::vector<std::string>& groups) {
  return BreakdownLayers(f, groups).at(i);
}

void check_programs_for_frame(const EffectScene& scene) {
  for (const EffectProgram& p : scene.programs)
    if (!p.textures.empty())
      throw InputError(scene.world->desc.file, "/materials/" + p.material,
                       "texture-valued effect parameters need the surface uv, which a path C frame (cached or "
                       "live) does not hold (use path A, or constant colours)");
}

film::ExrImage frame_from_film(const film::Film& film) {
  const film::FilmLayout& L = film.layout();
  const film::PixelRect& r = film.rect();
  film::ExrImage f;
  f.width = r.width();
  f.height = r.height();
  const size_t n = size_t(f.width) * size_t(f.height);
  std::vector<std::pair<std::string, std::string>> rgb = {
      {"albedo", "albedo"}, {"direct", "direct"}, {"indirect", "indirect"}, {"emission", "emission"}};
  for (const std::string& g : L.light_groups) rgb.push_back({"light." + g, "light." + g});
  if (L.effect_channels)
    for (const char* c : {"fx.direct_diffuse", "fx.direct_specular", "fx.indirect_diffuse", "fx.indirect_specular",
                          "fx.unshadowed", "fx.albedo"})
      rgb.push_back({c, c});
  rgb.push_back({"P", "P"});
  rgb.push_back({"N", "N"});
  auto plane = [&](const std::string& name) -> float* {
    std::vector<float>& v = f.channels[name];
    v.assign(n, 0.f);
    return v.data();
  };
  float *R = plane("R"), *G = plane("G"), *B = plane("B"), *A = plane("A"), *Z = plane("depth.Z");
  struct Out {
    std::string film_name;
    float *x, *y, *z;
  };
  std::vector<Out> outs;
  for (const auto& [layer, film_name] : rgb) {
    bool xyz = layer == "P" || layer == "N";
    outs.push_back({film_name, plane(layer + (xyz ? ".X" : ".R")), plane(layer + (xyz ? ".Y" : ".G")),
                    plane(layer + (xyz ? ".Z" : ".B"))});
  }
  std::vector<uint32_t>& objects = f.uint_channels["id.object"];
  std::vector<uint32_t>& materials = f.uint_channels["id.material"];
  objects.assign(n, film::kBackgroundId);
  materials.assign(n, film::kBackgroundId);
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      const size_t i = size_t(y - r.y0) * size_t(f.width) + size_t(x - r.x0);
      Color c = film.beauty(x, y);
      R[i] = c.r;
      G[i] = c.g;
      B[i] = c.b;
      A[i] = film.alpha(x, y);
      Z[i] = film.depth(x, y);
      for (const Out& o : outs) {
        Color v = film.channel(o.film_name, x, y);
        o.x[i] = v.r;
        o.y[i] = v.g;
        o.z[i] = v.b;
      }
      objects[i] = film.object_id(x, y);
      materials[i] = film.material_id(x, y);
    }
  // The EXR reader widens UINT channels to float too.
  for (const char* c : {"id.object", "id.material"}) {
    const std::vector<uint32_t>& u = f.uint_channels[c];
    std::vector<float>& v = f.channels[c];
    v.resize(n);
    for (size_t i = 0; i < n; ++i) v[i] = float(u[i]);
  }
  return f;
}

void check_frame(const EffectScene& scene, const film::ExrImage& frame, const std::string& frame_path) {
  const render::World& w = *scene.world;
  auto attr = frame.attributes.find("nytr/scene_json");
  if (attr == frame.attributes.end())
    throw InputError(frame_path, "header", "not a nytr-render frame (no nytr/scene_json attribute)");
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(attr->second);
  } catch (const nlohmann::json::exception&) {
    throw InputError(frame_path, "header nytr/scene_json", "not valid JSON");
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
    throw InputError(frame_path, "", "is " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                                         ", the scene " + std::to_string(w.desc.film.width) + "x" +
                                         std::to_string(w.desc.film.height));
  check_programs_for_frame(scene);
  bool effects = false;
  for (const EffectProgram& p : scene.programs) effects = effects || p.has_effects();
  std::vector<std::string> needed = {"R", "G", "B", "A", "depth.Z", "N.X", "N.Y", "N.Z", "P.X", "P.Y", "P.Z"};
  for (const char* l : {"direct", "indirect", "emission", "albedo"})
    for (const char* c : {".R", ".G", ".B"}) needed.push_back(std::string(l) + c);
  for (const std::string& g : w.light_group_names)
    for (const char* c : {".R", ".G", ".B"}) needed.push_back("light." + g + c);
  if (effects)
    for (const char* l : {"fx.direct_diffuse", "fx.direct_specular", "fx.indirect_diffuse", "fx.indirect_specular",
                          "fx.unshadowed", "fx.albedo"})
      for (const char* c : {".R", ".G", ".B"}) needed.push_back(std::string(l) + c);
  for (const std::string& c : needed)
    if (!frame.channels.count(c))
      throw InputError(frame_path, "channel " + c,
                       "missing: the effect nodes read it (render the frame with --set film.effect_channels=true)");
  for (const char* c : {"id.object", "id.material"})
    if (!frame.uint_channels.count(c)) throw InputError(frame_path, std::string("channel ") + c, "missing");
}

void apply_to_frame(const EffectScene& scene, const film::ExrImage& f, film::Film& out, int spp) {
  const render::World& w = *scene.world;
  const int W = f.width, H = f.height;
  const auto& objects = f.uint_channels.at("id.object");
  const auto& materials = f.uint_channels.at("id.material");
  const auto &A = need(f, "A"), &depth = need(f, "depth.Z");
  GBuffer g;
  g.resize(W, H);
  const float *NX = need(f, "N.X").data(), *NY = need(f, "N.Y").data(), *NZ = need(f, "N.Z").data();
  for (size_t i = 0; i < size_t(W) * size_t(H); ++i) {
    g.depth[i] = depth[i];
    g.N[i] = Vec3(NX[i], NY[i], NZ[i]);
    g.object_id[i] = objects[i];
    g.material_id[i] = materials[i];
  }
  std::vector<const OutlineParams*> outline_of(scene.programs.size(), nullptr);
  for (size_t m = 0; m < scene.programs.size(); ++m)
    if (scene.programs[m].outline) outline_of[m] = &*scene.programs[m].outline;
  std::vector<float> cov = outline_coverage(g, outline_of);
  std::vector<Color> groups(w.light_group_names.size());
  const Layer emission(f, "emission"), direct(f, "direct"), indirect(f, "indirect"), albedo(f, "albedo");
  const float *R = need(f, "R").data(), *G = need(f, "G").data(), *B = need(f, "B").data();
  const float *PX = need(f, "P.X").data(), *PY = need(f, "P.Y").data(), *PZ = need(f, "P.Z").data();
  std::vector<Layer> group_l;
  for (const std::string& gname : w.light_group_names) group_l.emplace_back(f, "light." + gname);
  bool effects = false;
  for (const EffectProgram& p : scene.programs) effects = effects || !p.nodes.empty();
  std::unique_ptr<BreakdownLayers> fx;
  if (effects) fx = std::make_unique<BreakdownLayers>(f, w.light_group_names);
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      size_t i = size_t(y) * size_t(W) + size_t(x);
      Color L(R[i], G[i], B[i]);
      uint32_t m = materials[i];
      Vec3 P(PX[i], PY[i], PZ[i]);
      if (m < scene.programs.size() && !scene.programs[m].nodes.empty()) {
        const EffectProgram& prog = scene.programs[m];
        LightBreakdown b = fx->at(i);
        EffectPoint pt;
        pt.sp.P = P;
        float n = glm::length(g.N[i]);
        pt.sp.N = n > 0.f ? g.N[i] / n : Vec3(0, 0, 1);
        pt.wo = w.camera.orthographic ? -w.camera.forward : glm::normalize(w.camera.position - P);
        pt.sp.wo = pt.wo;
        pt.sp.object_id = objects[i];
        Color sum(0.f);
        for (int s = 0; s < spp; ++s) {
          pt.film = Vec2(float(x), float(y)) + sample_offset(s);
          sum += prog.evaluate(&b, pt);
        }
        L = sum / float(spp);
      }
      if (cov[i] > 0.f) L = L * (1.f - cov[i]) + outline_of[materials[i]]->color * cov[i];
      film::SampleRecord rec;
      rec.L = L;
      rec.alpha = A[i];
      rec.emission = emission.at(i);
      rec.direct = direct.at(i);
      rec.indirect = indirect.at(i);
      for (size_t k = 0; k < groups.size(); ++k) groups[k] = group_l[k].at(i);
      rec.light_groups = groups.empty() ? nullptr : groups.data();
      rec.hit = objects[i] != film::kBackgroundId;
      if (rec.hit) {
        rec.depth = depth[i];
        rec.P = P;
        rec.N = g.N[i];
        rec.albedo = albedo.at(i);
        rec.object_id = objects[i];
        rec.material_id = materials[i];
      }
      out.add_sample(x, y, rec);
    }
  }
}

void write_effect_frame(const EffectScene& scene, const film::Film& out, const std::string& exr_path,
                        const std::string& png_path, int spp, const std::vector<film::Film::Attribute>& attributes) {
  const render::World& w = *scene.world;
  std::vector<film::Film::Attribute> header = attributes;
  for (film::Film::Attribute a : std::vector<film::Film::Attribute>{
           {"nytr/version", version_string()},
           {"nytr/scene", w.desc.file},
           {"nytr/scene_hash", w.desc.source_hash},
           {"nytr/scene_json", w.desc.document.dump()},
           {"nytr/spp", spp},
           {"nytr/light_groups", nlohmann::json(w.light_group_names).dump()},
       })
    header.push_back(std::move(a));
  out.write_exr(exr_path, w.object_names, w.material_names, header);
  if (!png_path.empty()) out.write_png(png_path);
}

double cached_to_files(const EffectScene& scene, const std::string& frame_path, const std::string& exr_path,
                       const std::string& png_path, int spp) {
  AtomicOutput exr_probe(exr_path);
  std::unique_ptr<AtomicOutput> png_probe;
  if (!png_path.empty()) png_probe = std::make_unique<AtomicOutput>(png_path);
  auto t0 = std::chrono::steady_clock::now();
  film::ExrImage frame = film::read_exr(frame_path);
  check_frame(scene, frame, frame_path);
  film::Film out(film::FilmLayout{frame.width, frame.height, scene.world->light_group_names});
  apply_to_frame(scene, frame, out, spp);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_effect_frame(scene, out, exr_path, png_path, spp,
                     {{"nytr/renderer", std::string("nytr-effect (path C: cached)")},
                      {"nytr/frame", frame_path},
                      {"nytr/render_seconds", seconds}});
  return seconds;
}

}  // namespace nytr::effector
