// intersect/heightmap.h — ray tracing a height grid in place: a tiled min-max mipmap traversal
// (Tevs, Ihrke, Seidel 2008, "Maximum mipmaps for fast, accurate, and scalable dynamic height field
// rendering"), registered as Embree user geometry so terrain, meshes and instances share one scene.
//
// The surface is the triangulated grid of formats/heightmap/SPEC.md: cell (x, y) split along the
// diagonal from (x, y) to (x+1, y+1) into triangle 0 (p00, p10, p11) and triangle 1 (p00, p11, p01),
// counter-clockwise from above; a triangle with a no-data corner is a hole. Each tile (a pyramid node
// of the file's tile level) is one Embree primitive bounded by its min-max box; inside a tile the
// quadtree of min-max nodes is walked front to back (its levels below the tile copied per tile into
// one small block, quantised outwards to 8 bits of the tile's range: 0.66 bytes per sample, a few
// cache lines per tile instead of one per node row) and each cell met is tested as two triangles
// with the watertight test of Woop, Benthin and Wald 2013 (shared edges computed from the same
// vertices, so no ray slips between triangles). Shadow rays stop at the first triangle found.
//
// Hits: primitive = 2 * (y * W + x) + triangle, u, v = barycentrics of the triangle's vertices 1 and
// 2 (as for an Embree triangle of the exported mesh), t and instance as for meshes.
#pragma once

#include <cstdint>

#include "core/math.h"
#include "intersect/intersector.h"

namespace nytr::heightmap {
class HeightmapFile;
}

namespace nytr::intersect {

// A view of a height grid (not owning: the arrays must outlive every scene it is added to). Local
// frame in metres: sample (x, y) at (x spacing_x, y spacing_y, height z_scale).
struct HeightField {
  uint32_t width = 0, height = 0;      // samples, >= 2
  const float* heights = nullptr;      // width * height, row-major, all finite
  const uint8_t* nodata = nullptr;     // packed no-data bits (heightmap/nyh.h), or nullptr
  const float* pyramid = nullptr;      // min-max pyramid, layout of heightmap::pyramid_layout()
  uint32_t tile_level = 6;             // tiles of 2^tile_level cells a side
  float spacing_x = 1, spacing_y = 1;  // metres
  float z_scale = 1;                   // vertical exaggeration, > 0
  bool smooth_normals = true;          // heightfield_surface: N from bilinear vertex normals

  // The arrays of a validated .nyh file (no copy; the file must stay open).
  static HeightField from_file(const heightmap::HeightmapFile& file, bool smooth_normals = true);

  uint32_t cell_of(uint32_t primitive) const { return primitive >> 1; }  // y * W + x
  uint32_t triangle_of(uint32_t primitive) const { return primitive & 1; }
};

class HeightfieldGeometry {
 public:
  // Registers `hf` with `scene` as user geometry; returns the mesh id to place with
  // scene.add_instance(id, object_to_world) (hits then report that instance index).
  static uint32_t add_to(EmbreeScene& scene, const HeightField& hf);
};

// What the renderer needs at a heightfield hit, in the heightfield's local frame (transform with the
// instance's object_to_world): P from the barycentrics (not o + t d), Ng the unit normal of the
// triangle (always facing up, +z side), N = Ng or the bilinear interpolation of the vertex normals
// (central differences of valid neighbours), uv = ((x + fx) / (W-1), (y + fy) / (H-1)), v north.
struct HeightfieldSurface {
  Vec3 P, Ng, N;
  Vec2 uv;
};
HeightfieldSurface heightfield_surface(const HeightField& hf, const Hit& hit);

// Local-frame bounds of the valid samples.
Bounds3 heightfield_bounds(const HeightField& hf);

// The three corners of triangle `primitive` in the local frame, and whether it exists (no corner is
// no-data): for reference intersectors, exporters and tests.
bool heightfield_triangle(const HeightField& hf, uint32_t primitive, Vec3& v0, Vec3& v1, Vec3& v2);

}  // namespace nytr::intersect
