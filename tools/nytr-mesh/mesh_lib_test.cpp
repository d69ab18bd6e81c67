#include "mesh_lib.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.h"
#include "import.h"
#include "mesh_test_files.h"
#include "pbs/graph.h"

namespace fs = std::filesystem;
using namespace nytr;
using namespace nytr::mesh;
using namespace nytr::mesh::testfiles;
using nlohmann::json;

namespace {

ImportResult import_text(const std::string& dir, const std::string& name, const std::string& text, double crease = 30) {
  write_text(dir + "/" + name, text);
  MeshOptions o;
  o.crease_angle_deg = crease;
  return import_mesh(dir + "/" + name, dir + "/out.nyg", o);
}

std::set<std::array<float, 3>> distinct_normals(const geometry::MeshData& m) {
  std::set<std::array<float, 3>> s;
  for (size_t i = 0; i < m.normals.size(); i += 3) s.insert({m.normals[i], m.normals[i + 1], m.normals[i + 2]});
  return s;
}

// The shade tree of material `name`.
json tree_of(const geometry::MeshData& m, const std::string& name) {
  for (const auto& r : m.materials)
    if (r.name == name) return json::parse(r.tree_json);
  ADD_FAILURE() << "no material " << name;
  return {};
}

json output_node(const json& t) { return t["nodes"][t["output"].get<std::string>()]; }

MtlMaterial mtl(std::function<void(MtlMaterial&)> f) {
  MtlMaterial m;
  m.name = "m";
  f(m);
  return m;
}

}  // namespace

// --- MTL mapping ---

TEST(MtlMapping, KdIsLambert) {
  json t = json::parse(mtl_shade_tree(mtl([](MtlMaterial& m) { m.kd = Rgb{0.5, 0.25, 1}; })));
  EXPECT_EQ(output_node(t)["type"], "lambert");
  EXPECT_EQ(output_node(t)["color"], json::array({0.5, 0.25, 1}));
  // Without Kd: 0.8 grey.
  EXPECT_EQ(output_node(json::parse(mtl_shade_tree(mtl([](MtlMaterial&) {}))))["color"], json::array({0.8, 0.8, 0.8}));
}

TEST(MtlMapping, KsAndNsArePhong) {
  json t = json::parse(mtl_shade_tree(mtl([](MtlMaterial& m) {
    m.kd = Rgb{0.5, 0.5, 0.5};
    m.ks = Rgb{0.2, 0.2, 0.2};
    m.ns = 80;
  })));
  json n = output_node(t);
  EXPECT_EQ(n["type"], "phong");
  EXPECT_EQ(n["diffuse"], json::array({0.5, 0.5, 0.5}));
  EXPECT_EQ(n["specular"], json::array({0.2, 0.2, 0.2}));
  EXPECT_EQ(n["exponent"], 80);
  // illum 1 is "no highlights": Ks is ignored. Ns 0 or black Ks: no lobe to make.
  for (auto f : std::vector<std::function<void(MtlMaterial&)>>{[](MtlMaterial& m) {
                                                                 m.ks = Rgb{0.2, 0.2, 0.2};
                                                                 m.ns = 80;
                                                                 m.illum = 1;
                                                               },
                                                               [](MtlMaterial& m) {
                                                                 m.ks = Rgb{0.2, 0.2, 0.2};
                                                                 m.ns = 0;
                                                               },
                                                               [](MtlMaterial& m) {
                                                                 m.ks = Rgb{0, 0, 0};
                                                                 m.ns = 80;
                                                               }})
    EXPECT_EQ(output_node(json::parse(mtl_shade_tree(mtl(f))))["type"], "lambert");
}

TEST(MtlMapping, KeIsEmissionAddedWhenTheMaterialAlsoReflects) {
  json t = json::parse(mtl_shade_tree(mtl([](MtlMaterial& m) {
    m.kd = Rgb{0.5, 0.5, 0.5};
    m.ke = Rgb{4, 3, 2};
  })));
  EXPECT_EQ(output_node(t)["type"], "add");
  EXPECT_EQ(t["nodes"][output_node(t)["a"].get<std::string>()]["type"], "lambert");
  json e = t["nodes"][output_node(t)["b"].get<std::string>()];
  EXPECT_EQ(e["type"], "emission");
  EXPECT_EQ(e["color"], json::array({4, 3, 2}));
  EXPECT_EQ(e["strength"], 1);
  // A black diffuse emitter is emission alone.
  t = json::parse(mtl_shade_tree(mtl([](MtlMaterial& m) {
    m.kd = Rgb{0, 0, 0};
    m.ke = Rgb{10, 10, 10};
  })));
  EXPECT_EQ(output_node(t)["type"], "emission");
  EXPECT_EQ(t["nodes"].size(), 1u);
}

TEST(MtlMapping, MapKdFeedsTheDiffuseInput) {
  json t = json::parse(mtl_shade_tree(mtl([](MtlMaterial& m) {
    m.kd = Rgb{1, 1, 1};
    m.ks = Rgb{0.1, 0.1, 0.1};
    m.ns = 10;
    m.map_kd = "/textures/wood.png";
  })));
  json n = output_node(t);
  EXPECT_EQ(n["type"], "phong");
  ASSERT_TRUE(n["diffuse"].is_string());
  json tex = t["nodes"][n["diffuse"].get<std::string>()];
  EXPECT_EQ(tex["type"], "image_texture");
  EXPECT_EQ(tex["file"], "/textures/wood.png");
}

TEST(MtlMapping, TransparencyWithNiAndIllum4to7AreDielectric) {
  json n = output_node(json::parse(mtl_shade_tree(mtl([](MtlMaterial& m) {
    m.ni = 1.33;
    m.d = 0.2;
  }))));
  EXPECT_EQ(n["type"], "dielectric");
  EXPECT_EQ(n["ior"], 1.33);
  for (int illum : {4, 6, 7}) {
    n = output_node(json::parse(mtl_shade_tree(mtl([&](MtlMaterial& m) { m.illum = illum; }))));
    EXPECT_EQ(n["type"], "dielectric") << illum;
    EXPECT_EQ(n["ior"], 1.5) << illum;
  }
  // d < 1 without Ni, or Ni with d = 1: not glass.
  EXPECT_EQ(output_node(json::parse(mtl_shade_tree(mtl([](MtlMaterial& m) { m.d = 0.5; }))))["type"], "lambert");
  EXPECT_EQ(output_node(json::parse(mtl_shade_tree(mtl([](MtlMaterial& m) {
              m.ni = 1.5;
              m.d = 1;
            }))))["type"],
            "lambert");
}

TEST(MtlMapping, Illum3And5AreMirrors) {
  json n = output_node(json::parse(mtl_shade_tree(mtl([](MtlMaterial& m) {
    m.illum = 3;
    m.ks = Rgb{0.9, 0.8, 0.7};
  }))));
  EXPECT_EQ(n["type"], "mirror");
  EXPECT_EQ(n["color"], json::array({0.9, 0.8, 0.7}));
  n = output_node(json::parse(mtl_shade_tree(mtl([](MtlMaterial& m) { m.illum = 5; }))));
  EXPECT_EQ(n["type"], "mirror");
  EXPECT_EQ(n["color"], json::array({1, 1, 1}));
}

TEST(MtlParse, ReadsEveryFieldTheMappingNeeds) {
  std::string dir = fresh_dir("mtl_parse");
  write_text(dir + "/a.mtl",
             "# comment\nnewmtl glass\nKd 1 1 1\nKs 0.5\nNs 10\nNi 1.45\nTr 0.75\nillum 7\nKe 0 0 0\n"
             "newmtl lamp shade\nKe 1 2 3\nmap_Kd -s 1 1 1 -bm 0.5 tex/my wood.png\n");
  auto list = parse_mtl(dir + "/a.mtl");
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].name, "glass");
  EXPECT_EQ(*list[0].ks, (Rgb{0.5, 0.5, 0.5}));
  EXPECT_EQ(*list[0].ni, 1.45);
  EXPECT_DOUBLE_EQ(*list[0].d, 0.25);  // from Tr
  EXPECT_EQ(*list[0].illum, 7);
  EXPECT_EQ(list[1].name, "lamp shade");
  EXPECT_EQ(*list[1].ke, (Rgb{1, 2, 3}));
  EXPECT_EQ(list[1].map_kd, (fs::path(dir) / "tex/my wood.png").lexically_normal().string());
  EXPECT_EQ(list[1].map_kd_line, 12);
  write_text(dir + "/b.mtl", "newmtl m\nmap_Ks s.png\nmap_Bump -bm 2.5 h.png\nnorm n.png\n");
  auto b = parse_mtl(dir + "/b.mtl");
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].map_ks, (fs::path(dir) / "s.png").lexically_normal().string());
  EXPECT_EQ(b[0].bump, (fs::path(dir) / "h.png").lexically_normal().string());
  EXPECT_EQ(b[0].bump_multiplier, 2.5);
  EXPECT_EQ(b[0].norm_line, 4);
}

TEST(MtlParse, ErrorsNameTheLine) {
  std::string dir = fresh_dir("mtl_errors");
  for (auto [text, message] :
       std::vector<std::pair<std::string, std::string>>{{"newmtl a\nKd 1 x 1\n", "found 'x'"},
                                                        {"newmtl a\n\nNs nan\n", "NaN"},
                                                        {"newmtl a\nKd -1 0 0\n", "negative"},
                                                        {"newmtl a\nillum 12\n", "illumination model"},
                                                        {"Kd 1 1 1\n", "before the first 'newmtl'"}}) {
    write_text(dir + "/e.mtl", text);
    try {
      parse_mtl(dir + "/e.mtl");
      ADD_FAILURE() << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), dir + "/e.mtl");
      EXPECT_EQ(e.where(),
                message == "NaN" ? "line 3" : (message.find("before") != std::string::npos ? "line 1" : "line 2"));
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

// --- glTF mapping ---

// A mapped tree compiles as a shade tree (texture files are checked at compile time, so only
// trees without textures are compiled here).
pbs::CompiledMaterial compiled(const std::string& tree) {
  return pbs::compile_material(json::parse(tree), "m", "test", "/m", ".");
}

TEST(GltfMapping, MetalsAreTintedPerfectRoughConductors) {
  PbrMaterial m;
  m.base_color = {1, 0.5, 0};
  m.metallic = 1;
  m.roughness = 0.4;
  std::string tree = gltf_shade_tree(m);
  json n = output_node(json::parse(tree));
  EXPECT_EQ(n["type"], "rough_conductor");
  EXPECT_EQ(n["preset"], "perfect");
  EXPECT_EQ(n["color"], json::array({1, 0.5, 0}));
  EXPECT_DOUBLE_EQ(n["roughness"].get<double>(), 0.4);
  auto c = compiled(tree);
  ASSERT_EQ(c.terms.size(), 1u);
  EXPECT_EQ(c.terms[0].kind, pbs::ClosureTerm::Kind::rough_conductor);
}

TEST(GltfMapping, DielectricsAreADiffuseBaseUnderAnIor15Coat) {
  PbrMaterial m;
  m.base_color = {0.5, 0.5, 0.5};
  m.metallic = 0;
  m.roughness = 0.3;
  std::string tree = gltf_shade_tree(m);
  json t = json::parse(tree);
  EXPECT_EQ(output_node(t)["type"], "add");
  EXPECT_DOUBLE_EQ(t["nodes"]["diffuse"]["color"][0].get<double>(), 0.48);  // 0.96 x base
  EXPECT_EQ(t["nodes"]["coat"]["eta"], 1.5);
  EXPECT_EQ(t["nodes"]["coat"]["k"], 0);
  auto c = compiled(tree);
  ASSERT_EQ(c.terms.size(), 2u);
  // The coat is the Fresnel reflectance of IOR 1.5: 4% at normal incidence (before masking).
  pbs::BSDF b(Frame(), Vec3(0, 0, 1));
  c.build_bsdf(pbs::ShadingPoint{}, b);
  EXPECT_EQ(b.lobe_count(), 2);
  EXPECT_NEAR(b.albedo().r, 0.48f + 0.04f, 0.02f);
}

TEST(GltfMapping, PartialMetalsMixAndTexturesFeedEveryInput) {
  PbrMaterial m;
  m.metallic = 0.5;
  m.roughness = 0.8;
  json t = json::parse(gltf_shade_tree(m));
  EXPECT_EQ(output_node(t)["type"], "mix");
  EXPECT_EQ(output_node(t)["factor"], 0.5);
  m.base_color_texture = "/t/base.png";
  m.metallic_roughness_texture = "/t/mr.png";
  m.normal_texture = "/t/n.png";
  m.normal_scale = 0.7;
  t = json::parse(gltf_shade_tree(m));
  EXPECT_EQ(output_node(t)["type"], "normal_map");
  EXPECT_EQ(output_node(t)["strength"], 0.7);
  EXPECT_EQ(t["nodes"]["normal_texture"]["colorspace"], "linear");
  EXPECT_EQ(t["nodes"]["base_bsdf"]["type"], "mix");
  EXPECT_EQ(t["nodes"]["base_bsdf"]["factor"], "metallic");
  EXPECT_EQ(t["nodes"]["metallic_map"]["channel"], "b");
  EXPECT_EQ(t["nodes"]["roughness_map"]["channel"], "g");
  EXPECT_EQ(t["nodes"]["metal"]["roughness"], "roughness");
  EXPECT_EQ(t["nodes"]["metal"]["color"], "base_color");
  EXPECT_EQ(t["nodes"]["diffuse_color"]["a"], "base_color");
  EXPECT_EQ(t["nodes"]["metallic_roughness"]["colorspace"], "linear");
}

TEST(GltfMapping, EmissionAndTexture) {
  PbrMaterial m;
  m.metallic = 0;
  m.emissive = {1, 1, 0};
  m.emissive_strength = 5;
  m.base_color_texture = "/t/base.png";
  json t = json::parse(gltf_shade_tree(m));
  EXPECT_EQ(output_node(t)["type"], "add");
  json e = t["nodes"]["emission"];
  EXPECT_EQ(e["strength"], 5);
  EXPECT_EQ(t["nodes"]["base_color"]["file"], "/t/base.png");
  EXPECT_EQ(t["nodes"]["base_color"]["colorspace"], "srgb");
  auto c = compiled(gltf_shade_tree([] {
    PbrMaterial p;
    p.emissive = {1, 1, 0};
    p.emissive_strength = 5;
    return p;
  }()));
  EXPECT_NEAR(c.emission(pbs::ShadingPoint{}, true).r, 5.f, 1e-6f);
}

TEST(MtlMapping, SpecularBumpAndNormalMaps) {
  json t = json::parse(mtl_shade_tree(mtl([](MtlMaterial& m) {
    m.kd = Rgb{0.5, 0.5, 0.5};
    m.map_ks = "/t/spec.png";
    m.bump = "/t/h.png";
    m.bump_multiplier = 3;
  })));
  EXPECT_EQ(output_node(t)["type"], "bump");
  EXPECT_DOUBLE_EQ(output_node(t)["strength"].get<double>(), 0.03);
  EXPECT_EQ(t["nodes"]["base_bsdf"]["type"], "phong");
  EXPECT_EQ(t["nodes"]["base_bsdf"]["specular"], "specular_texture");
  EXPECT_EQ(t["nodes"]["base_bsdf"]["exponent"], 32);
  EXPECT_EQ(t["nodes"]["bump_height"]["input"], "bump_texture");
  t = json::parse(mtl_shade_tree(mtl([](MtlMaterial& m) {
    m.norm = "/t/n.png";
    m.bump = "/t/h.png";
  })));
  EXPECT_EQ(output_node(t)["type"], "normal_map");  // norm wins over bump
  EXPECT_EQ(t["nodes"]["normal_texture"]["file"], "/t/n.png");
}

// --- Normals ---

TEST(CreaseNormals, CubeAt30DegreesIsFlat) {
  std::string dir = fresh_dir("cube");
  ImportResult r = import_text(dir, "cube.obj", cube_obj(), 30);
  EXPECT_EQ(r.mesh.indices.size(), 36u);
  EXPECT_EQ(r.mesh.positions.size() / 3, 24u);
  auto normals = distinct_normals(r.mesh);
  EXPECT_EQ(normals.size(), 6u);  // 24 vertex normals, one of 6 axis directions each
  for (const auto& n : normals) EXPECT_FLOAT_EQ(std::abs(n[0]) + std::abs(n[1]) + std::abs(n[2]), 1.f);
  // Every face's normal points outwards.
  for (size_t t = 0; t < r.mesh.indices.size() / 3; ++t) {
    uint32_t v = r.mesh.indices[3 * t];
    Vec3 p(r.mesh.positions[3 * v], r.mesh.positions[3 * v + 1], r.mesh.positions[3 * v + 2]);
    Vec3 n(r.mesh.normals[3 * v], r.mesh.normals[3 * v + 1], r.mesh.normals[3 * v + 2]);
    EXPECT_GT(glm::dot(n, p - Vec3(0.5f)), 0.f);
  }
}

TEST(CreaseNormals, CreaseAngleSemantics) {
  std::string dir = fresh_dir("cube_angles");
  // 90-degree edges: sharp below 90, smooth above.
  EXPECT_EQ(import_text(dir, "cube.obj", cube_obj(), 89).mesh.positions.size() / 3, 24u);
  ImportResult smooth = import_text(dir, "cube.obj", cube_obj(), 91);
  EXPECT_EQ(smooth.mesh.positions.size() / 3, 8u);
  for (size_t v = 0; v < 8; ++v) {
    Vec3 p(smooth.mesh.positions[3 * v], smooth.mesh.positions[3 * v + 1], smooth.mesh.positions[3 * v + 2]);
    Vec3 n(smooth.mesh.normals[3 * v], smooth.mesh.normals[3 * v + 1], smooth.mesh.normals[3 * v + 2]);
    EXPECT_NEAR(glm::dot(n, glm::normalize(p - Vec3(0.5f))), 1.f, 1e-5f);  // symmetric corner: the diagonal
  }
  EXPECT_EQ(import_text(dir, "cube.obj", cube_obj(), 180).mesh.positions.size() / 3, 8u);
  // 0 = flat: even the two triangles of one quad keep their own (equal) normals per face.
  EXPECT_EQ(distinct_normals(import_text(dir, "cube.obj", cube_obj(), 0).mesh).size(), 6u);
}

TEST(CreaseNormals, FineSphereIsSmooth) {
  std::string dir = fresh_dir("sphere");
  ImportResult r = import_text(dir, "sphere.obj", sphere_obj(32, 64), 30);
  const size_t unique_points = 2 + 31 * 64;
  EXPECT_EQ(r.mesh.positions.size() / 3, unique_points);  // no vertex split
  for (size_t v = 0; v < unique_points; ++v) {
    Vec3 p(r.mesh.positions[3 * v], r.mesh.positions[3 * v + 1], r.mesh.positions[3 * v + 2]);
    Vec3 n(r.mesh.normals[3 * v], r.mesh.normals[3 * v + 1], r.mesh.normals[3 * v + 2]);
    EXPECT_GT(glm::dot(n, glm::normalize(p)), 0.999f) << v;
  }
}

TEST(CreaseNormals, FileNormalsAreKept) {
  std::string dir = fresh_dir("file_normals");
  ImportResult r = import_text(dir, "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nvn 0 1 0\nf 1//1 2//2 3//1\n");
  ASSERT_EQ(r.mesh.normals.size(), 9u);
  EXPECT_EQ(r.mesh.normals[2], 1.f);  // normalised
  EXPECT_EQ(r.mesh.normals[4], 1.f);
}

// --- OBJ structure ---

TEST(ObjImport, ObjectAndMaterialNamesAndUvs) {
  std::string dir = fresh_dir("names");
  write_text(dir + "/m.mtl", "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n");
  ImportResult r = import_text(dir, "scene.obj",
                               "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                               "f 1 2 3\n"                                 // before any o/g/usemtl
                               "o table\nusemtl red\nf 1/1 2/2 3/3 4/4\n"  // a quad
                               "g leg one\nusemtl blue\nf 1 2 4\n"
                               "o table\nf 2 3 4\n");  // back to table, still blue
  const auto& m = r.mesh;
  EXPECT_EQ(m.object_names, (std::vector<std::string>{"scene", "table", "leg one"}));
  ASSERT_EQ(m.materials.size(), 3u);
  EXPECT_EQ(m.materials[0].name, "default");
  EXPECT_EQ(m.materials[1].name, "red");
  EXPECT_EQ(m.materials[2].name, "blue");
  EXPECT_EQ(m.triangle_object, (std::vector<uint32_t>{0, 1, 1, 2, 1}));
  EXPECT_EQ(m.triangle_material, (std::vector<uint32_t>{0, 1, 1, 2, 2}));
  EXPECT_EQ(tree_of(m, "default")["nodes"]["bsdf"]["color"], json::array({0.8, 0.8, 0.8}));
  // uvs: kept where given, (0, 0) elsewhere.
  ASSERT_EQ(m.uvs.size(), 2 * m.positions.size() / 3);
  // The quad's corner at (1, 1, 0) has vt 1 1.
  int found = 0;
  for (size_t c = 3; c < 9; ++c) {
    uint32_t v = m.indices[c];
    if (m.positions[3 * v] == 1.f && m.positions[3 * v + 1] == 1.f) {
      EXPECT_EQ(m.uvs[2 * v], 1.f);
      EXPECT_EQ(m.uvs[2 * v + 1], 1.f);
      ++found;
    }
  }
  EXPECT_GE(found, 1);
  EXPECT_EQ(m.source_hash.size(), 16u);
  EXPECT_EQ(json::parse(m.settings_json)["crease_angle_deg"], 30.0);
}

TEST(ObjImport, ConcavePolygonIsTriangulatedInside) {
  std::string dir = fresh_dir("concave");
  // An L-shaped hexagon: a fan from vertex 1 would leave the polygon.
  ImportResult r = import_text(dir, "l.obj", "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nf 1 2 3 4 5 6\n");
  ASSERT_EQ(r.mesh.indices.size(), 12u);
  double area = 0;
  for (size_t t = 0; t < 4; ++t) {
    auto P = [&](int k) {
      uint32_t v = r.mesh.indices[3 * t + k];
      return glm::dvec3(r.mesh.positions[3 * v], r.mesh.positions[3 * v + 1], r.mesh.positions[3 * v + 2]);
    };
    double a = glm::cross(P(1) - P(0), P(2) - P(0)).z / 2;
    EXPECT_GT(a, 0);  // same winding as the polygon
    area += a;
  }
  EXPECT_DOUBLE_EQ(area, 3.0);
}

// --- PLY and glTF through assimp ---

TEST(PlyImport, AsciiAndBinary) {
  std::string dir = fresh_dir("ply");
  write_text(dir + "/tri_a.ply", triangle_ply_ascii());
  write_bytes(dir + "/tri_b.ply", triangle_ply_binary());
  for (const char* name : {"tri_a", "tri_b"}) {
    ImportResult r = import_mesh(dir + "/" + name + ".ply", dir + "/o.nyg", {});
    EXPECT_EQ(r.mesh.indices.size(), 3u);
    EXPECT_EQ(r.mesh.positions.size(), 9u);
    EXPECT_EQ(r.mesh.object_names, std::vector<std::string>{name});
    ASSERT_EQ(r.mesh.materials.size(), 1u);
    EXPECT_EQ(r.mesh.materials[0].name, "default");
    EXPECT_EQ(r.mesh.normals[2], 1.f);  // counter-clockwise in the xy plane: +z
  }
}

TEST(GltfImport, NodeTransformNamesUvsAndMaterial) {
  std::string dir = fresh_dir("gltf");
  write_text(dir + "/t.gltf", triangle_gltf());
  ImportResult r = import_mesh(dir + "/t.gltf", dir + "/o.nyg", {});
  const auto& m = r.mesh;
  EXPECT_EQ(m.object_names, std::vector<std::string>{"tri_node"});
  ASSERT_EQ(m.positions.size(), 9u);
  // translation 10, scale 2: (1,0,0) -> (12,0,0)
  std::set<std::array<float, 3>> pts;
  for (size_t i = 0; i < 9; i += 3) pts.insert({m.positions[i], m.positions[i + 1], m.positions[i + 2]});
  EXPECT_EQ(pts, (std::set<std::array<float, 3>>{{10, 0, 0}, {12, 0, 0}, {10, 2, 0}}));
  EXPECT_EQ(m.uvs.size(), 6u);
  ASSERT_EQ(m.materials.size(), 1u);
  EXPECT_EQ(m.materials[0].name, "gold");
  json n = output_node(tree_of(m, "gold"));
  EXPECT_EQ(n["type"], "rough_conductor");
  EXPECT_EQ(n["color"], json::array({1, 0.8, 0.2}));
}

TEST(GltfImport, MirroringTransformKeepsNormalsOutward) {
  std::string dir = fresh_dir("gltf_mirror");
  GltfOptions o;
  o.scale = "[-1, 1, 1]";
  write_text(dir + "/t.gltf", triangle_gltf(o));
  ImportResult r = import_mesh(dir + "/t.gltf", dir + "/o.nyg", {});
  // Winding flipped with the mirror, so the geometric normal still agrees with the +z shading normal.
  auto P = [&](int k) {
    uint32_t v = r.mesh.indices[k];
    return Vec3(r.mesh.positions[3 * v], r.mesh.positions[3 * v + 1], r.mesh.positions[3 * v + 2]);
  };
  Vec3 ng = glm::cross(P(1) - P(0), P(2) - P(0));
  EXPECT_GT(ng.z, 0.f);
  EXPECT_EQ(r.mesh.normals[2], 1.f);
}

TEST(GltfImport, GlbEmbeddedTextureIsExtractedNextToTheOutput) {
  std::string dir = fresh_dir("glb");
  GltfOptions o;
  o.texture = true;
  o.material_json =
      R"({"name": "painted", "pbrMetallicRoughness": {"metallicFactor": 0, "roughnessFactor": 0.9}, "emissiveFactor": [0.5, 0.5, 0.5]})";
  write_bytes(dir + "/t.glb", triangle_glb(o));
  build_geometry(dir + "/t.glb", dir + "/scene.nyg", {});
  geometry::GeometryFile f = geometry::GeometryFile::open(dir + "/scene.nyg");
  ASSERT_EQ(f.materials().size(), 1u);
  json t = json::parse(f.materials()[0].tree_json);
  EXPECT_EQ(output_node(t)["type"], "add");
  // Named relative to the .nyg's folder, where the renderer looks for it.
  EXPECT_EQ(t["nodes"]["base_color"]["file"], "scene.tex0.png");
  const std::string file = dir + "/scene.tex0.png";
  ASSERT_TRUE(fs::exists(file));
  EXPECT_EQ(fs::file_size(file), kTinyPng.size());
  EXPECT_EQ(t["nodes"]["bsdf"]["type"], "add");  // a dielectric: diffuse base + coat
  EXPECT_EQ(t["nodes"]["diffuse_color"]["a"], "base_color");
}

TEST(GltfImport, ExternalTexturePathIsRelativeInTheOutputsFolderElseAbsolute) {
  std::string dir = fresh_dir("gltf_tex");
  GltfOptions o;
  o.texture = true;
  o.external_image = "base.png";
  write_bytes(dir + "/base.png", kTinyPng);
  write_text(dir + "/t.gltf", triangle_gltf(o));
  ImportResult r = import_mesh(dir + "/t.gltf", dir + "/o.nyg", {});
  EXPECT_TRUE(r.textures.empty());
  EXPECT_EQ(json::parse(r.mesh.materials[0].tree_json)["nodes"]["base_color"]["file"], "base.png");
  fs::create_directories(dir + "/out");
  r = import_mesh(dir + "/t.gltf", dir + "/out/o.nyg", {});
  EXPECT_EQ(json::parse(r.mesh.materials[0].tree_json)["nodes"]["base_color"]["file"], dir + "/base.png");
}

// A .nyg and the textures extracted beside it keep working when their folder is moved: the material
// compiles (its texture read) against the moved .nyg's folder, as the renderer does it.
TEST(BuildGeometry, ExtractedTexturesFollowAMovedFolder) {
  std::string dir = fresh_dir("moved");
  GltfOptions o;
  o.texture = true;
  fs::create_directories(dir + "/a");
  write_bytes(dir + "/model.glb", triangle_glb(o));
  // A relative output path, from another working directory.
  const fs::path cwd = fs::current_path();
  fs::current_path(dir);
  build_geometry("model.glb", "a/m.nyg", {});
  fs::current_path(cwd);
  fs::rename(dir + "/a", dir + "/b");
  geometry::GeometryFile f = geometry::GeometryFile::open(dir + "/b/m.nyg");
  ASSERT_EQ(f.materials().size(), 1u);
  json tree = json::parse(f.materials()[0].tree_json);
  EXPECT_EQ(tree["nodes"]["base_color"]["file"], "m.tex0.png");
  EXPECT_NO_THROW(pbs::compile_material(tree, "m", dir + "/b/m.nyg", "/materials/m", dir + "/b"));
  EXPECT_THROW(pbs::compile_material(tree, "m", dir + "/b/m.nyg", "/materials/m", dir + "/a"), nytr::Error);
}

TEST(BuildGeometry, WritesAFileTheReaderAccepts) {
  std::string dir = fresh_dir("build");
  write_text(dir + "/cube.obj", cube_obj());
  build_geometry(dir + "/cube.obj", dir + "/cube.nyg", {});
  geometry::GeometryFile f = geometry::GeometryFile::open(dir + "/cube.nyg");
  EXPECT_EQ(f.triangle_count(), 12u);
  EXPECT_EQ(f.bounds().hi, Vec3(1.f));
  EXPECT_EQ(f.source_path(), dir + "/cube.obj");
  EXPECT_EQ(f.object_names(), std::vector<std::string>{"cube"});
}

TEST(Names, ValidUtf8WithoutControlCharactersOnly) {
  EXPECT_EQ(name_problem("plain name"), "");
  EXPECT_EQ(name_problem("caf\xc3\xa9 \xe6\x9c\xa8 \xf0\x9f\x8c\xb2"), "");  // 2-, 3- and 4-byte sequences
  EXPECT_EQ(name_problem("a\tb"), "control character at byte 2 of the name");
  EXPECT_EQ(name_problem("ab\x7f"), "control character at byte 3 of the name");
  EXPECT_EQ(name_problem("\xc2\x9b[31m"), "control character at byte 1 of the name");  // C1 CSI
  EXPECT_EQ(name_problem("caf\xe9"), "invalid UTF-8 at byte 4 of the name (truncated sequence)");
  EXPECT_EQ(name_problem("\xc0\xaf"), "invalid UTF-8 at byte 1 of the name");          // overlong '/'
  EXPECT_EQ(name_problem("\xe0\x80\xaf"), "invalid UTF-8 at byte 1 of the name");      // overlong
  EXPECT_EQ(name_problem("\xed\xa0\x80"), "invalid UTF-8 at byte 1 of the name");      // a surrogate
  EXPECT_EQ(name_problem("\xf4\x90\x80\x80"), "invalid UTF-8 at byte 1 of the name");  // above U+10FFFF
  EXPECT_EQ(name_problem("a\x80"), "invalid UTF-8 at byte 2 of the name");
  EXPECT_THROW(check_name("x\x01", "f.obj", "line 3", "'o'"), InputError);
  EXPECT_NO_THROW(check_name("x", "f.obj", "line 3", "'o'"));
}

TEST(Files, ResolveReferenceKeepsInsideTheModelFolder) {
  std::string dir = fresh_dir("resolve_reference");
  fs::create_directories(dir + "/m/sub");
  const std::string model = dir + "/m/model.obj";
  EXPECT_EQ(resolve_reference(model, "sub/a.png", false, model, "line 1", "texture"), dir + "/m/sub/a.png");
  EXPECT_EQ(resolve_reference(model, "sub/../b.png", false, model, "line 1", "texture"), dir + "/m/b.png");
  // Resolved against another file's folder, still checked against the model's.
  EXPECT_EQ(resolve_reference(model, "../c.png", false, model, "line 1", "texture", dir + "/m/sub/lib.mtl"),
            dir + "/m/c.png");
  for (const std::string& bad : {std::string("../x.png"), std::string("/etc/passwd"), std::string("sub/../../x.png"),
                                 dir + "/x.png", std::string("")})
    EXPECT_THROW(resolve_reference(model, bad, false, model, "line 1", "texture"), InputError) << bad;
  EXPECT_EQ(resolve_reference(model, "../x.png", true, model, "line 1", "texture"), dir + "/x.png");
  write_text(dir + "/outside.png", "x");
  fs::create_symlink(dir + "/outside.png", dir + "/m/link.png");
  EXPECT_THROW(resolve_reference(model, "link.png", false, model, "line 1", "texture"), InputError);
  try {
    resolve_reference(model, "../x.png", false, dir + "/m/lib.mtl", "line 7", "texture");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lib.mtl:line 7: texture '../x.png' is outside the model's folder"),
              std::string::npos)
        << e.what();
  }
}

TEST(Files, SameFileAndCheckOutput) {
  std::string dir = fresh_dir("same_file");
  write_text(dir + "/a.obj", "x");
  write_text(dir + "/b.obj", "x");
  fs::create_hard_link(dir + "/a.obj", dir + "/hard.nyg");
  fs::create_symlink(dir + "/a.obj", dir + "/soft.nyg");
  EXPECT_TRUE(same_file(dir + "/a.obj", dir + "/a.obj"));
  EXPECT_TRUE(same_file(dir + "/a.obj", dir + "/hard.nyg"));
  EXPECT_TRUE(same_file(dir + "/soft.nyg", dir + "/a.obj"));
  EXPECT_FALSE(same_file(dir + "/a.obj", dir + "/b.obj"));  // equal bytes, another file
  EXPECT_FALSE(same_file(dir + "/a.obj", dir + "/missing.nyg"));
  EXPECT_NO_THROW(check_output(dir + "/new.nyg", {dir + "/a.obj", dir + "/b.obj"}));
  EXPECT_NO_THROW(check_output(dir + "/NEW.NYG", {dir + "/a.obj"}));
  EXPECT_THROW(check_output(dir + "/hard.nyg", {dir + "/b.obj", dir + "/a.obj"}), UsageError);
  EXPECT_THROW(check_output(dir + "/soft.nyg", {dir + "/a.obj"}), UsageError);
  EXPECT_THROW(check_output(dir + "/a.obj", {}), UsageError);
  EXPECT_THROW(check_output(dir + "/out", {}), UsageError);
}

TEST(GltfCheck, AcceptsTheTestFilesAndListsExternalFiles) {
  std::string dir = fresh_dir("gltf_check");
  write_bytes(dir + "/t.png", kTinyPng);
  GltfOptions o;
  o.texture = true;
  o.external_image = "t.png";
  const std::string text = triangle_gltf(o);
  std::vector<std::string> inputs;
  EXPECT_NO_THROW(check_gltf(dir + "/t.gltf", std::vector<uint8_t>(text.begin(), text.end()), false, {}, inputs));
  EXPECT_EQ(inputs, std::vector<std::string>{dir + "/t.png"});
  inputs.clear();
  EXPECT_NO_THROW(check_gltf(dir + "/t.glb", triangle_glb(), true, {}, inputs));
  EXPECT_TRUE(inputs.empty());
  // The GLB's BIN chunk is the only buffer without a uri.
  std::string no_uri = text;
  no_uri.replace(no_uri.find("\"uri\": \"data:"), std::string("\"uri\": ").size(), "\"x\": ");
  EXPECT_THROW(check_gltf(dir + "/t.gltf", std::vector<uint8_t>(no_uri.begin(), no_uri.end()), false, {}, inputs),
               InputError);
  // Every length of a truncated GLB is refused, none crashes.
  const std::vector<uint8_t> glb = triangle_glb();
  for (size_t n = 0; n < glb.size(); ++n)
    EXPECT_THROW(check_gltf(dir + "/t.glb", std::vector<uint8_t>(glb.begin(), glb.begin() + std::ptrdiff_t(n)), true,
                            {}, inputs),
                 InputError)
        << n;
}

TEST(PlyCheck, FacesNeedThreeIndicesAndVerticesNeedXyz) {
  const std::string ply = triangle_ply_ascii();
  auto bytes = [](const std::string& s) { return std::vector<uint8_t>(s.begin(), s.end()); };
  EXPECT_NO_THROW(check_ply("t.ply", bytes(ply)));
  for (const char* face : {"0", "1 0", "2 0 1"}) {
    std::string bad = ply;
    bad.replace(bad.find("3 0 1 2"), 7, face);
    EXPECT_THROW(check_ply("t.ply", bytes(bad)), InputError) << face;
  }
  for (const char* axis : {"property float x\n", "property float y\n", "property float z\n"}) {
    std::string bad = ply;
    bad.erase(bad.find(axis), std::strlen(axis));
    EXPECT_THROW(check_ply("t.ply", bytes(bad)), InputError) << axis;
  }
}

// The check must read the header as assimp does: assimp takes the first of two format lines (a
// fuzzed file with "format ascii ci\tply" then "format binary_big_endian 1.0" made it leak).
TEST(PlyCheck, OneFormatLineOfVersionOne) {
  const std::string ply = triangle_ply_ascii();
  auto error = [&](const std::string& from, const std::string& to) {
    std::string bad = ply;
    bad.replace(bad.find(from), from.size(), to);
    try {
      check_ply("t.ply", std::vector<uint8_t>(bad.begin(), bad.end()));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(error("format ascii 1.0\n", "format ascii 1.0\nformat binary_big_endian 1.0\n"),
            "t.ply:line 3: a second 'format' line");
  EXPECT_EQ(error("format ascii 1.0\n", "format ascii 2.0\n"),
            "t.ply:line 2: expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
  EXPECT_EQ(error("format ascii 1.0\n", "format ascii 1.0 x\n"),
            "t.ply:line 2: expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
  EXPECT_EQ(error("format ascii 1.0\n", "format ascii 1.0\n"), "accepted");
  // Only white space after the last declared item (assimp reads on, fails and leaks its mesh).
  EXPECT_EQ(error("3 0 1 2\n", "3 0 1 2\n \t\r\n\n"), "accepted");
  EXPECT_EQ(error("3 0 1 2\n", "3 0 1 2\n\n1 2 3\n"),
            "t.ply:line 15: data after the last item the header declares (6 bytes)");
}
