// Crease-aware vertex normals with CGAL's polygon-mesh processing. The only CGAL translation unit
// of nytr-mesh (CGAL headers cost a lot of compile time).
//
// Each corner (face, vertex) starts in its own group; corners on either side of an edge that
// PMP::detect_sharp_edges does not mark are merged, so the corners around a vertex split into fans
// bounded by sharp edges. A fan's normal is the corner-angle-weighted mean of its face normals
// (Thürmer & Wüthrich 1998, "Computing vertex normals from polygonal facets"), which does not
// depend on how the surface happens to be tessellated.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/compute_normal.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Surface_mesh.h>

#include <array>
#include <numeric>

#include "import.h"

namespace nytr::mesh {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
using VertexIndex = SurfaceMesh::Vertex_index;
using FaceIndex = SurfaceMesh::Face_index;
using HalfedgeIndex = SurfaceMesh::Halfedge_index;
namespace PMP = CGAL::Polygon_mesh_processing;

struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(uint32_t a, uint32_t b) { parent[find(a)] = find(b); }
};

// Angle of triangle (a, b, c) at a.
double corner_angle(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  glm::dvec3 u = b - a, v = c - a;
  return std::atan2(glm::length(glm::cross(u, v)), glm::dot(u, v));
}

}  // namespace

CornerNormals crease_normals(const std::vector<Vec3>& points, const std::vector<uint32_t>& triangles,
                             double crease_angle_deg) {
  const size_t nt = triangles.size() / 3;
  SurfaceMesh sm;
  std::vector<VertexIndex> vertex(points.size(), SurfaceMesh::null_vertex());
  auto shared_vertex = [&](uint32_t i) {
    if (vertex[i] == SurfaceMesh::null_vertex())
      vertex[i] = sm.add_vertex(Point(points[i].x, points[i].y, points[i].z));
    return vertex[i];
  };
  // A triangle that would make the mesh non-manifold (or disagrees in orientation with its
  // neighbours) gets vertices of its own: it is then shaded flat, but every triangle has a face.
  std::vector<FaceIndex> face(nt, SurfaceMesh::null_face());
  std::vector<std::array<VertexIndex, 3>> used(nt);
  for (size_t t = 0; t < nt; ++t) {
    uint32_t a = triangles[3 * t], b = triangles[3 * t + 1], c = triangles[3 * t + 2];
    if (a == b || b == c || a == c) continue;  // degenerate: handled below
    used[t] = {shared_vertex(a), shared_vertex(b), shared_vertex(c)};
    FaceIndex f = sm.add_face(used[t][0], used[t][1], used[t][2]);
    if (f == SurfaceMesh::null_face()) {
      auto own = [&](uint32_t i) { return sm.add_vertex(Point(points[i].x, points[i].y, points[i].z)); };
      used[t] = {own(a), own(b), own(c)};
      f = sm.add_face(used[t][0], used[t][1], used[t][2]);
    }
    face[t] = f;
  }

  auto face_normal = sm.add_property_map<FaceIndex, Kernel::Vector_3>("f:normal", CGAL::NULL_VECTOR).first;
  PMP::compute_face_normals(sm, face_normal);
  auto sharp = sm.add_property_map<SurfaceMesh::Edge_index, bool>("e:sharp", false).first;
  if (crease_angle_deg < 180.0) PMP::detect_sharp_edges(sm, std::max(0.0, crease_angle_deg), sharp);

  // Corners are halfedges: the halfedge of face f pointing at v is corner (f, v).
  UnionFind groups(sm.number_of_halfedges());
  for (HalfedgeIndex h : sm.halfedges()) {
    if (sm.is_border(h)) continue;
    HalfedgeIndex across = sm.opposite(sm.next(h));  // same target, neighbouring face
    if (!sm.is_border(across) && !sharp[sm.edge(sm.next(h))]) groups.unite(uint32_t(h.idx()), uint32_t(across.idx()));
  }

  std::vector<glm::dvec3> sum(sm.number_of_halfedges(), glm::dvec3(0.0));
  std::vector<glm::dvec3> point_of(sm.number_of_vertices());
  for (VertexIndex v : sm.vertices()) {
    const Point& p = sm.point(v);
    point_of[v.idx()] = glm::dvec3(p.x(), p.y(), p.z());
  }
  for (FaceIndex f : sm.faces()) {
    const auto& n = face_normal[f];
    glm::dvec3 fn(n.x(), n.y(), n.z());
    if (!std::isfinite(fn.x + fn.y + fn.z)) continue;
    for (HalfedgeIndex h : sm.halfedges_around_face(sm.halfedge(f))) {
      const glm::dvec3& a = point_of[sm.target(h).idx()];
      const glm::dvec3& b = point_of[sm.target(sm.next(h)).idx()];
      const glm::dvec3& c = point_of[sm.source(h).idx()];
      sum[groups.find(uint32_t(h.idx()))] += corner_angle(a, b, c) * fn;
    }
  }

  CornerNormals out;
  out.corner.assign(3 * nt, 0);
  std::vector<int64_t> group_slot(sm.number_of_halfedges(), -1);
  std::vector<int64_t> point_slot(points.size(), -1);  // some normal at each point, for degenerate triangles
  auto emit = [&](const glm::dvec3& s) {
    double l = glm::length(s);
    out.normals.push_back(l > 0 && std::isfinite(l) ? Vec3(s / l) : Vec3(0, 0, 1));
    return uint32_t(out.normals.size() - 1);
  };
  for (size_t t = 0; t < nt; ++t) {
    if (face[t] == SurfaceMesh::null_face()) continue;
    for (HalfedgeIndex h : sm.halfedges_around_face(sm.halfedge(face[t]))) {
      // Which corner of triangle t this halfedge ends at.
      int k = 0;
      while (k < 2 && used[t][k] != sm.target(h)) ++k;
      uint32_t root = groups.find(uint32_t(h.idx()));
      if (group_slot[root] < 0) group_slot[root] = emit(sum[root]);
      out.corner[3 * t + k] = uint32_t(group_slot[root]);
      uint32_t pi = triangles[3 * t + k];
      if (point_slot[pi] < 0) point_slot[pi] = group_slot[root];
    }
  }
  int64_t up = -1;
  for (size_t t = 0; t < nt; ++t) {
    if (face[t] != SurfaceMesh::null_face()) continue;
    for (int k = 0; k < 3; ++k) {
      int64_t s = point_slot[triangles[3 * t + k]];
      if (s < 0) s = up >= 0 ? up : (up = emit(glm::dvec3(0, 0, 1)));
      out.corner[3 * t + k] = uint32_t(s);
    }
  }
  return out;
}

}  // namespace nytr::mesh
