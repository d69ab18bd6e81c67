#include <embree3/rtcore.h>

#include <atomic>
#include <glm/gtc/type_ptr.hpp>
#include <string>
#include <vector>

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
  Bounds3 bounds;
};

EmbreeScene::EmbreeScene() : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice("");
  if (!impl_->device) throw RuntimeError("cannot create the Embree device (error " + std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
  rtcSetDeviceErrorFunction(impl_->device, embree_error, nullptr);
  impl_->top = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->top, RTC_BUILD_QUALITY_HIGH);
}

EmbreeScene::~EmbreeScene() {
  for (RTCScene s : impl_->meshes) rtcReleaseScene(s);
  if (impl_->top) rtcReleaseScene(impl_->top);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

uint32_t EmbreeScene::add_mesh(const float* positions, uint32_t vertex_count, const uint32_t* indices,
                               uint32_t triangle_count) {
  RTCScene s = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, positions, 0, 3 * sizeof(float),
                             vertex_count);
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, indices, 0, 3 * sizeof(uint32_t),
                             triangle_count);
  rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_HIGH);
  rtcCommitGeometry(g);
  rtcAttachGeometryByID(s, g, 0);
  rtcReleaseGeometry(g);
  rtcCommitScene(s);
  impl_->meshes.push_back(s);
  return uint32_t(impl_->meshes.size() - 1);
}

uint32_t EmbreeScene::add_instance(uint32_t mesh, const Mat4& xf) {
  RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_INSTANCE);
  rtcSetGeometryInstancedScene(g, impl_->meshes.at(mesh));
  rtcSetGeometryTimeStepCount(g, 1);
  rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, glm::value_ptr(xf));
  rtcCommitGeometry(g);
  unsigned id = rtcAttachGeometry(impl_->top, g);
  rtcReleaseGeometry(g);
  return id;
}

void EmbreeScene::commit() {
  rtcCommitScene(impl_->top);
  RTCBounds b;
  rtcGetSceneBounds(impl_->top, &b);
  impl_->bounds = Bounds3{};
  if (b.lower_x <= b.upper_x) {
    impl_->bounds.extend(Vec3(b.lower_x, b.lower_y, b.lower_z));
    impl_->bounds.extend(Vec3(b.upper_x, b.upper_y, b.upper_z));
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
  hit.t = rh.ray.tfar;
  hit.instance = rh.hit.instID[0];
  hit.primitive = rh.hit.primID;
  hit.u = rh.hit.u;
  hit.v = rh.hit.v;
  return true;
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
