// world/world.cpp — the shading geometry of a hit, ray spawning, and build_world: the material
// table, the objects and the lights (world/build.h), in that order.
#include "world/world.h"

#include <algorithm>

#include "geometry/nyg.h"
#include "heightmap/nyh.h"
#include "intersect/heightmap.h"
#include "world/build.h"

namespace nytr::world {

World::~World() = default;

namespace {

// A hit on a height grid: the heightfield gives the local surface; the instance places it.
SurfaceInteraction heightfield_interaction(const World& w, const Instance& inst, const intersect::Hit& hit) {
  intersect::HeightfieldSurface hs = intersect::heightfield_surface(*inst.heightfield, hit);
  SurfaceInteraction si;
  si.P = Vec3(inst.to_world * Vec4(hs.P, 1.f));
  si.Ng = glm::normalize(inst.normal_to_world * hs.Ng);
  si.N = glm::normalize(inst.normal_to_world * hs.N);
  if (glm::dot(si.N, si.Ng) < 0.f) si.N = -si.N;
  si.uv = hs.uv;
  si.instance = hit.instance;
  si.object_id = inst.object_id_base;
  si.material_id = inst.material_ids[0];
  si.material = &w.materials[si.material_id];
  if (si.material->needs_differentials()) {
    // uv spans the grid: u east over (W-1) cells, v north over (H-1) (heights ignored: the footprint
    // only needs the tangent plane's scale).
    const intersect::HeightField& hf = *inst.heightfield;
    glm::mat3 m(inst.to_world);
    si.dpdu = m * Vec3(float(hf.width - 1) * hf.spacing_x, 0.f, 0.f);
    si.dpdv = m * Vec3(0.f, float(hf.height - 1) * hf.spacing_y, 0.f);
  }
  return si;
}

}  // namespace

SurfaceInteraction World::interaction(const intersect::Ray& ray, const intersect::Hit& hit) const {
  const Instance& inst = instances[hit.instance];
  if (inst.heightfield) return heightfield_interaction(*this, inst, hit);
  const geometry::GeometryFile& g = *inst.geometry;
  const uint32_t* idx = g.indices() + size_t(hit.primitive) * 3;
  const float* pos = g.positions();
  auto vertex = [&](uint32_t i) { return Vec3(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]); };
  Vec3 p0 = vertex(idx[0]), p1 = vertex(idx[1]), p2 = vertex(idx[2]);
  if (!inst.identity) {
    p0 = Vec3(inst.to_world * Vec4(p0, 1.f));
    p1 = Vec3(inst.to_world * Vec4(p1, 1.f));
    p2 = Vec3(inst.to_world * Vec4(p2, 1.f));
  }
  const float b1 = hit.u, b2 = hit.v, b0 = 1.f - b1 - b2;
  SurfaceInteraction si;
  // Barycentric interpolation is more precise than o + t d far from the origin.
  si.P = p0 * b0 + p1 * b1 + p2 * b2;
  Vec3 ng = glm::cross(p1 - p0, p2 - p0);
  float len = glm::length(ng);
  si.Ng = len > 0.f ? ng * (1.f / len) : -ray.d;  // one division, not three
  si.N = si.Ng;
  if (const float* n = g.normals()) {
    auto normal = [&](uint32_t i) { return Vec3(n[3 * i], n[3 * i + 1], n[3 * i + 2]); };
    Vec3 ns = normal(idx[0]) * b0 + normal(idx[1]) * b1 + normal(idx[2]) * b2;
    if (!inst.identity) ns = inst.normal_to_world * ns;
    float l = glm::length(ns);
    if (l > 0.f) {
      ns *= 1.f / l;
      si.N = glm::dot(ns, si.Ng) < 0.f ? -ns : ns;
    }
  }
  Vec2 uv0(0.f, 0.f), uv1(1.f, 0.f), uv2(0.f, 1.f);  // without uvs: the barycentrics
  if (const float* uv = g.uvs()) {
    auto tex = [&](uint32_t i) { return Vec2(uv[2 * i], uv[2 * i + 1]); };
    uv0 = tex(idx[0]);
    uv1 = tex(idx[1]);
    uv2 = tex(idx[2]);
  }
  si.uv = uv0 * b0 + uv1 * b1 + uv2 * b2;
  si.instance = hit.instance;
  si.object_id = inst.object_id_base + g.triangle_object()[hit.primitive];
  si.material_id = inst.material_ids[g.triangle_material()[hit.primitive]];
  si.material = &materials[si.material_id];
  if (si.material->needs_differentials()) {
    // dP/du and dP/dv of the triangle's affine uv parameterisation (pbrt-v4, Triangle::InteractionFromIntersection).
    Vec2 d02 = uv0 - uv2, d12 = uv1 - uv2;
    Vec3 p02 = p0 - p2, p12 = p1 - p2;
    float det = d02.x * d12.y - d02.y * d12.x;
    if (std::abs(det) > 1e-12f) {
      float inv = 1.f / det;
      si.dpdu = (d12.y * p02 - d02.y * p12) * inv;
      si.dpdv = (d02.x * p12 - d12.x * p02) * inv;
    }
    if (!is_finite(si.dpdu) || !is_finite(si.dpdv) || glm::length(glm::cross(si.dpdu, si.dpdv)) == 0.f) {
      Frame f(si.Ng);  // degenerate uvs: any tangent frame
      si.dpdu = f.s;
      si.dpdv = f.t;
    }
  }
  si.light = inst.triangle_light.empty() ? -1 : inst.triangle_light[hit.primitive];
  return si;
}

pbs::ShadingPoint World::shading_point(const SurfaceInteraction& si, const intersect::Ray& ray, float footprint) const {
  pbs::ShadingPoint sp;
  sp.P = si.P;
  sp.N = si.N;
  sp.uv = si.uv;
  sp.object_id = si.object_id;
  sp.wo = -ray.d;
  const pbs::CompiledMaterial& m = *si.material;
  if (m.needs_object_space()) {
    const Instance& inst = instances[si.instance];
    sp.P_object = inst.identity ? si.P : Vec3(inst.to_object * Vec4(si.P, 1.f));
    sp.N_object = inst.identity ? si.N : glm::normalize(inst.normal_to_object * si.N);
  }
  if (m.needs_differentials()) {
    sp.dpdu = si.dpdu;
    sp.dpdv = si.dpdv;
    if (footprint > 0.f) {
      // Two offsets of the cone's width across the ray, carried along the ray onto the tangent plane,
      // then written in the (dP/du, dP/dv) basis by least squares: the footprint's uv axes
      // (the ray-differential construction of Igehy 1999 with a cone's width).
      Frame across(ray.d);
      float cos_n = glm::dot(ray.d, si.Ng);
      if (std::abs(cos_n) < 0.05f) cos_n = std::copysign(0.05f, cos_n);  // bound the grazing stretch
      auto on_plane = [&](const Vec3& e) { return e - ray.d * (glm::dot(e, si.Ng) / cos_n); };
      Vec3 dpdx = on_plane(across.s * footprint), dpdy = on_plane(across.t * footprint);
      float a = glm::dot(sp.dpdu, sp.dpdu), b = glm::dot(sp.dpdu, sp.dpdv), c = glm::dot(sp.dpdv, sp.dpdv);
      float det = a * c - b * b;
      if (det > 0.f) {
        auto solve = [&](const Vec3& d) {
          float pu = glm::dot(d, sp.dpdu), pv = glm::dot(d, sp.dpdv);
          return Vec2((c * pu - b * pv) / det, (a * pv - b * pu) / det);
        };
        sp.duv_dx = solve(dpdx);
        sp.duv_dy = solve(dpdy);
        if (!std::isfinite(sp.duv_dx.x + sp.duv_dx.y + sp.duv_dy.x + sp.duv_dy.y)) sp.duv_dx = sp.duv_dy = Vec2(0.f);
      }
    }
  }
  return sp;
}

intersect::Ray World::spawn(const Vec3& P, const Vec3& Ng, const Vec3& dir) const {
  float scale = ray_epsilon * (1.f + max_component(glm::abs(P)));
  intersect::Ray r;
  r.o = P + Ng * (glm::dot(dir, Ng) > 0.f ? scale : -scale);
  r.d = dir;
  return r;
}

intersect::Ray World::spawn_to(const Vec3& P, const Vec3& Ng, const Vec3& dir, float dist) const {
  intersect::Ray r = spawn(P, Ng, dir);
  float scale = ray_epsilon * (1.f + max_component(glm::abs(P)));
  r.tmax = std::isinf(dist) ? kInfinity : std::max(0.f, dist * (1.f - 1e-4f) - 2.f * scale);
  return r;
}

std::unique_ptr<World> build_world(scene::SceneDesc desc, const ProgressFn& progress) {
  auto world = std::make_unique<World>();
  World& w = *world;
  w.desc = std::move(desc);
  w.camera = Camera(w.desc.camera, w.desc.film.width, w.desc.film.height);
  auto embree = std::make_unique<intersect::EmbreeScene>();
  build::MaterialTable materials(w);
  build::add_objects(w, materials, *embree, progress);
  if (progress) progress(0.8, "building acceleration structure");
  embree->commit();
  w.bounds = embree->bounds();
  w.intersector = std::move(embree);
  build::add_lights(w);
  if (progress) progress(1.0, "scene ready");
  return world;
}

}  // namespace nytr::world
