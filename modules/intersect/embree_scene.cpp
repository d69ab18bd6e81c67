#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <glm/gtc/type_ptr.hpp>
#include <string>
#include <vector>

#include "core/check.h"
#include "core/error.h"
#include "core/log.h"
#include "intersect/intersector.h"

namespace nytr::intersect {
namespace {

// One device error callback for all Embree errors (STYLE.md).
void embree_error(void*, RTCError code, const char* message) {
  if (code == RTC_ERROR_NONE) return;
  throw RuntimeError(std::string("Embree error ") + std::to_string(int(code)) + ": " + (message ? message : ""));
}

}  // namespace

struct EmbreeScene::Impl {
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<RTCScene> meshes;
  struct MeshSource {
    const float* positions;
    uint32_t vertex_count;
    const uint32_t* indices;
    uint32_t triangle_count;
    GeometryFactory factory;  // set for add_geometry() sources
  };
  std::vector<MeshSource> sources;
  struct Placement {
    uint32_t mesh;
    Mat4 xf;
  };
  std::vector<Placement> placements;
  std::vector<uint32_t> instance_of_geom;  // top-level geometry id -> instance index
  Bounds3 bounds;

  // A hit as Embree reports it (one ray or one lane of a packet), in nytr's terms.
  Hit hit_of(float t, unsigned geom_id, unsigned inst_id, unsigned prim_id, float u, float v) const {
    Hit h;
    h.t = t;
    h.instance = instance_of_geom[inst_id != RTC_INVALID_GEOMETRY_ID ? inst_id : geom_id];
    h.primitive = prim_id;
    h.u = u;
    h.v = v;
    return h;
  }
};

EmbreeScene::EmbreeScene() : impl_(std::make_unique<Impl>()) {
  // Embree's AVX2 kernels at most: on the benchmark machine (AMD EPYC with AVX-512) its AVX-512
  // single-ray BVH8 traversal was 2-3% slower per path traced sample than the AVX2 one (Cornell box,
  // 8 alternating rounds). A cap, not a requirement: machines without AVX2 still get their best ISA.
  impl_->device = rtcNewDevice("max_isa=avx2");
  if (!impl_->device)
    throw RuntimeError("cannot create the Embree device (error " + std::to_string(int(rtcGetDeviceError(nullptr))) +
                       ")");
  rtcSetDeviceErrorFunction(impl_->device, embree_error, nullptr);
  impl_->top = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->top, RTC_BUILD_QUALITY_HIGH);
}

EmbreeScene::~EmbreeScene() {
  for (RTCScene s : impl_->meshes)
    if (s) rtcReleaseScene(s);
  if (impl_->top) rtcReleaseScene(impl_->top);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

namespace {
RTCGeometry triangle_geometry(RTCDevice device, const float* positions, uint32_t vertex_count, const uint32_t* indices,
                              uint32_t triangle_count) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, positions, 0, 3 * sizeof(float),
                             vertex_count);
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, indices, 0, 3 * sizeof(uint32_t),
                             triangle_count);
  rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_HIGH);
  rtcCommitGeometry(g);
  return g;
}
}  // namespace

uint32_t EmbreeScene::add_mesh(const float* positions, uint32_t vertex_count, const uint32_t* indices,
                               uint32_t triangle_count) {
  impl_->sources.push_back({positions, vertex_count, indices, triangle_count, {}});
  impl_->meshes.push_back(nullptr);
  return uint32_t(impl_->meshes.size() - 1);
}

uint32_t EmbreeScene::add_geometry(GeometryFactory make) {
  NYTR_CHECK(make);
  impl_->sources.push_back({nullptr, 0, nullptr, 0, std::move(make)});
  impl_->meshes.push_back(nullptr);
  return uint32_t(impl_->meshes.size() - 1);
}

static RTCGeometry source_geometry(RTCDevice device, const EmbreeScene::GeometryFactory& factory,
                                   const float* positions, uint32_t vertex_count, const uint32_t* indices,
                                   uint32_t triangle_count) {
  if (factory) return static_cast<RTCGeometry>(factory(device));
  return triangle_geometry(device, positions, vertex_count, indices, triangle_count);
}

static RTCScene build_prototype(RTCDevice device, const EmbreeScene::GeometryFactory& factory, const float* positions,
                                uint32_t vertex_count, const uint32_t* indices, uint32_t triangle_count) {
  RTCScene s = rtcNewScene(device);
  rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry g = source_geometry(device, factory, positions, vertex_count, indices, triangle_count);
  rtcAttachGeometryByID(s, g, 0);
  rtcReleaseGeometry(g);
  rtcCommitScene(s);
  return s;
}

uint32_t EmbreeScene::add_instance(uint32_t mesh, const Mat4& xf) {
  NYTR_CHECK(mesh < impl_->sources.size());
  impl_->placements.push_back({mesh, xf});
  return uint32_t(impl_->placements.size() - 1);
}

void EmbreeScene::commit() {
  Impl& m = *impl_;
  std::vector<int> uses(m.sources.size(), 0);
  for (const auto& p : m.placements) ++uses[p.mesh];
  for (uint32_t i = 0; i < m.placements.size(); ++i) {
    const Impl::Placement& p = m.placements[i];
    const Impl::MeshSource& src = m.sources[p.mesh];
    unsigned id;
    if (uses[p.mesh] == 1 && p.xf == Mat4(1.f)) {
      RTCGeometry g =
          source_geometry(m.device, src.factory, src.positions, src.vertex_count, src.indices, src.triangle_count);
      id = rtcAttachGeometry(m.top, g);
      rtcReleaseGeometry(g);
    } else {
      if (!m.meshes[p.mesh])
        m.meshes[p.mesh] =
            build_prototype(m.device, src.factory, src.positions, src.vertex_count, src.indices, src.triangle_count);
      RTCGeometry g = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(g, m.meshes[p.mesh]);
      rtcSetGeometryTimeStepCount(g, 1);
      rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, glm::value_ptr(p.xf));
      rtcCommitGeometry(g);
      id = rtcAttachGeometry(m.top, g);
      rtcReleaseGeometry(g);
    }
    if (m.instance_of_geom.size() <= id) m.instance_of_geom.resize(id + 1, UINT32_MAX);
    m.instance_of_geom[id] = i;
  }
  rtcCommitScene(m.top);
  RTCBounds b;
  rtcGetSceneBounds(m.top, &b);
  m.bounds = Bounds3{};
  if (b.lower_x <= b.upper_x) {
    m.bounds.extend(Vec3(b.lower_x, b.lower_y, b.lower_z));
    m.bounds.extend(Vec3(b.upper_x, b.upper_y, b.upper_z));
  }
}

bool EmbreeScene::intersect(const Ray& ray, Hit& hit) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = ray.o.x;
  rh.ray.org_y = ray.o.y;
  rh.ray.org_z = ray.o.z;
  rh.ray.dir_x = ray.d.x;
  rh.ray.dir_y = ray.d.y;
  rh.ray.dir_z = ray.d.z;
  rh.ray.tnear = ray.tmin;
  rh.ray.tfar = ray.tmax;
  rh.ray.time = 0.f;
  rh.ray.mask = 0xffffffffu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->top, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit = impl_->hit_of(rh.ray.tfar, rh.hit.geomID, rh.hit.instID[0], rh.hit.primID, rh.hit.u, rh.hit.v);
  return true;
}

void EmbreeScene::intersect_coherent(std::span<const Ray> rays, std::span<Hit> hits, std::span<uint8_t> found) const {
  NYTR_CHECK(hits.size() == rays.size() && found.size() == rays.size());
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  for (size_t base = 0; base < rays.size(); base += 8) {
    const int n = int(std::min<size_t>(8, rays.size() - base));
    alignas(32) RTCRayHit8 rh;
    alignas(32) int valid[8];
    for (int k = 0; k < 8; ++k) {
      // Unused lanes repeat the first ray (finite values) and are masked off.
      const Ray& r = rays[base + size_t(k < n ? k : 0)];
      valid[k] = k < n ? -1 : 0;
      rh.ray.org_x[k] = r.o.x;
      rh.ray.org_y[k] = r.o.y;
      rh.ray.org_z[k] = r.o.z;
      rh.ray.dir_x[k] = r.d.x;
      rh.ray.dir_y[k] = r.d.y;
      rh.ray.dir_z[k] = r.d.z;
      rh.ray.tnear[k] = r.tmin;
      rh.ray.tfar[k] = r.tmax;
      rh.ray.time[k] = 0.f;
      rh.ray.mask[k] = 0xffffffffu;
      rh.ray.id[k] = unsigned(k);
      rh.ray.flags[k] = 0;
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect8(valid, impl_->top, &ctx, &rh);
    for (int k = 0; k < n; ++k) {
      const size_t i = base + size_t(k);
      found[i] = rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
      if (found[i])
        hits[i] = impl_->hit_of(rh.ray.tfar[k], rh.hit.geomID[k], rh.hit.instID[0][k], rh.hit.primID[k], rh.hit.u[k],
                                rh.hit.v[k]);
    }
  }
}

bool EmbreeScene::occluded(const Ray& ray) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r;
  r.org_x = ray.o.x;
  r.org_y = ray.o.y;
  r.org_z = ray.o.z;
  r.dir_x = ray.d.x;
  r.dir_y = ray.d.y;
  r.dir_z = ray.d.z;
  r.tnear = ray.tmin;
  r.tfar = ray.tmax;
  r.time = 0.f;
  r.mask = 0xffffffffu;
  r.id = 0;
  r.flags = 0;
  rtcOccluded1(impl_->top, &ctx, &r);
  return r.tfar < 0.f;
}

Bounds3 EmbreeScene::bounds() const { return impl_->bounds; }

}  // namespace nytr::intersect
