// intersect/intersector.h — the intersector interface (DESIGN.md §4).
//
// The renderer only sees this: rays in, hits out. One implementation, EmbreeScene: triangle meshes
// with instancing, and heightmaps as Embree user geometry whose intersect callback is the
// min-max-mipmap traversal (heightmap.h). Embree's headers stay in the .cpp files. Every query is
// a virtual call on this interface.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>

#include "core/math.h"

namespace nytr::intersect {

struct Ray {
  Vec3 o, d;
  float tmin = 0.f, tmax = kInfinity;
};

struct Hit {
  float t = kInfinity;
  uint32_t instance = 0;   // index of the instance (scene object) hit
  uint32_t primitive = 0;  // triangle index within its mesh
  float u = 0.f, v = 0.f;  // barycentrics of vertices 1 and 2
};

class Intersector {
 public:
  virtual ~Intersector() = default;
  virtual bool intersect(const Ray& ray, Hit& hit) const = 0;
  // The same for a batch of rays that travel close together (a pixel's camera rays): found[i] and
  // hits[i] as intersect(rays[i], hits[i]) would give. The spans have equal sizes. Implementations
  // may trace them as packets (Embree: eight at a time); this default traces them one by one.
  virtual void intersect_coherent(std::span<const Ray> rays, std::span<Hit> hits, std::span<uint8_t> found) const {
    for (size_t i = 0; i < rays.size(); ++i) found[i] = intersect(rays[i], hits[i]);
  }
  // Any hit in (tmin, tmax): for shadow rays.
  virtual bool occluded(const Ray& ray) const = 0;
  virtual Bounds3 bounds() const = 0;
};

// Triangle meshes in Embree, instanced with affine transforms. Vertex and index arrays are shared
// with Embree (not copied) and must outlive the scene; `positions` must be readable 16 bytes past
// the last vertex (the .nyg layout guarantees it).
class EmbreeScene : public Intersector {
 public:
  EmbreeScene();
  ~EmbreeScene() override;
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  uint32_t add_mesh(const float* positions, uint32_t vertex_count, const uint32_t* indices, uint32_t triangle_count);
  // Places a mesh in the scene; returns the instance index that hits report. A mesh placed once
  // with the identity transform is put in the top-level scene directly (no instance traversal,
  // noticeably faster for single-object scenes); others become Embree instances.
  uint32_t add_instance(uint32_t mesh, const Mat4& object_to_world);
  // Geometry implemented outside this file (the heightmap's Embree user geometry). At commit(),
  // `make(device)` is called with the RTCDevice once per placement and returns a new, committed
  // RTCGeometry in object space (both as void*, so Embree's headers stay out of this one); the
  // factory, and whatever it owns, lives as long as the scene. Returns a mesh id for add_instance().
  using GeometryFactory = std::function<void*(void* rtc_device)>;
  uint32_t add_geometry(GeometryFactory make);
  void commit();

  bool intersect(const Ray& ray, Hit& hit) const override;
  // Packets of eight (rtcIntersect8, coherent context): for nearly parallel rays from one point,
  // one traversal serves all eight.
  void intersect_coherent(std::span<const Ray> rays, std::span<Hit> hits, std::span<uint8_t> found) const override;
  bool occluded(const Ray& ray) const override;
  Bounds3 bounds() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nytr::intersect
