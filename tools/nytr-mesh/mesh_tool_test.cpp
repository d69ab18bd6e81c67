// Runs the real nytr-mesh binary: good input gives a clean stderr; each kind of bad input gives
// exit code 3, one error naming the file and place, and no output file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "geometry/nyg.h"
#include "mesh_test_files.h"
#include "tool_run.h"

namespace fs = std::filesystem;
using namespace nytr::mesh::testfiles;

namespace {

using nytr::test::ToolRun;

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// `args` are shell words; the streams are captured outside `dir`, so only the tool writes there.
ToolRun run(const std::string&, const std::string& args) {
  return nytr::test::run_command(std::string(NYTR_MESH_EXE) + " " + args, "", 60);
}

// Only the input files are left in `dir`: no output, no temporary.
void expect_only(const std::string& dir, std::set<std::string> names) {
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_TRUE(names.count(e.path().filename().string())) << "left behind: " << e.path();
}

struct BadCase {
  std::string name;                               // test label
  std::string file;                               // input file name
  std::string content;                            // input bytes
  std::string expected;                           // text the error must contain (besides the file name)
  std::map<std::string, std::string> extra = {};  // other files next to the input
};

std::string bytes_str(const std::vector<uint8_t>& b) { return std::string(b.begin(), b.end()); }

std::string repeat(const std::string& s, size_t n) {
  std::string out;
  out.reserve(s.size() * n);
  for (size_t i = 0; i < n; ++i) out += s;
  return out;
}
std::string replace(std::string s, const std::string& from, const std::string& to) {
  size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}
std::string erase(const std::string& s, const std::string& what) { return replace(s, what, ""); }
// The triangle PLY with its face line replaced.
std::string ply_with_face(const std::string& face) { return replace(triangle_ply_ascii(), "3 0 1 2", face); }
// The binary triangle PLY with the face's index count set to n (the indices stay).
std::string binary_ply_face_count(uint8_t n) {
  std::string b = bytes_str(triangle_ply_binary());
  b[b.size() - 13] = char(n);
  return b;
}
std::string with_u32(std::string b, size_t at, uint32_t v) {
  std::memcpy(&b[at], &v, 4);
  return b;
}
// One polygon over n vertices on a circle.
std::string huge_face_obj(int n) {
  std::ostringstream s;
  for (int i = 0; i < n; ++i) s << "v " << std::cos(i * 6.283185 / n) << " " << std::sin(i * 6.283185 / n) << " 0\n";
  s << "f";
  for (int i = 1; i <= n; ++i) s << " " << i;
  s << "\n";
  return s.str();
}
// The triangle glTF with the value at a JSON pointer replaced.
std::string edit_gltf(const std::string& pointer, const nlohmann::json& value) {
  nlohmann::json j = nlohmann::json::parse(triangle_gltf());
  j[nlohmann::json::json_pointer(pointer)] = value;
  return j.dump();
}
std::string gltf_with_image(const std::string& uri) {
  GltfOptions o;
  o.texture = true;
  o.external_image = uri;
  return triangle_gltf(o);
}
const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

}  // namespace

TEST(MeshTool, GoodInputHasCleanStderrAndAReadableOutput) {
  std::string dir = fresh_dir("tool_good");
  write_text(dir + "/m.mtl", "newmtl red\nKd 1 0 0\nKs 0.1 0.1 0.1\nNs 20\n");
  write_text(dir + "/cube.obj", "mtllib m.mtl\nusemtl red\n" + cube_obj());
  ToolRun r = run(dir, dir + "/cube.obj -o " + dir + "/cube.nyg -q");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, "");
  nytr::geometry::GeometryFile f = nytr::geometry::GeometryFile::open(dir + "/cube.nyg");
  EXPECT_EQ(f.triangle_count(), 12u);
  EXPECT_EQ(f.materials().at(0).name, "red");
  // Without -q: progress only, no warning or error.
  r = run(dir, dir + "/cube.obj -o " + dir + "/cube2.nyg --crease-angle 180");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("error"), std::string::npos) << r.err;
  expect_only(dir, {"m.mtl", "cube.obj", "cube.nyg", "cube2.nyg"});
}

TEST(MeshTool, GoodGltfGlbAndPly) {
  std::string dir = fresh_dir("tool_good_formats");
  GltfOptions o;
  o.texture = true;
  write_text(dir + "/t.gltf", triangle_gltf());
  write_bytes(dir + "/t.glb", triangle_glb(o));
  write_text(dir + "/a.ply", triangle_ply_ascii());
  write_bytes(dir + "/b.ply", triangle_ply_binary());
  for (const char* in : {"t.gltf", "t.glb", "a.ply", "b.ply"}) {
    ToolRun r = run(dir, dir + "/" + in + " -o " + dir + "/" + in + ".nyg -q");
    EXPECT_EQ(r.code, 0) << in << ": " << r.err;
    EXPECT_EQ(r.err, "") << in;
    EXPECT_NO_THROW(nytr::geometry::GeometryFile::open(dir + "/" + in + ".nyg")) << in;
  }
  EXPECT_TRUE(fs::exists(dir + "/t.glb.tex0.png"));
  // Without -q the tool says what it extracted and where.
  ToolRun r = run(dir, dir + "/t.glb -o " + dir + "/u.nyg");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("extracted texture " + dir + "/u.tex0.png"), std::string::npos) << r.err;
}

TEST(MeshTool, BadInputsExitWith3AndLeaveNoOutput) {
  const float nan = std::nanf("");
  GltfOptions nan_gltf;
  nan_gltf.x0 = nan;
  GltfOptions missing_tex;
  missing_tex.texture = true;
  missing_tex.external_image = "nowhere.png";
  std::vector<uint8_t> glb = triangle_glb();
  std::string cube = cube_obj();
  const std::vector<BadCase> cases = {
      {"truncated obj", "t.obj", cube.substr(0, cube.find("v 1 1 1") + 5), "t.obj:line 8: 'v': expected 3 coordinates"},
      {"truncated obj face", "t.obj", cube.substr(0, cube.rfind(' ', cube.rfind(' ') - 1)),
       "line 15: face with 2 vertices"},
      {"garbage obj", "g.obj",
       std::string("\x7f"
                   "ELF\x02\x01\x01\0\0\0",
                   10),
       "g.obj:byte 7: not a text file"},
      {"nan obj", "n.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n", "n.obj:line 2: 'v': NaN value 'nan'"},
      {"inf obj", "i.obj", "v 0 0 0\nv 1 0 0\nv 0 1e39 0\nf 1 2 3\n",
       "i.obj:line 3: 'v': value '1e39' is out of float range"},
      {"index obj", "x.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n",
       "x.obj:line 4: vertex index 4 is out of range (3 vertices"},
      {"negative index obj", "x.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n",
       "x.obj:line 4: vertex index -4 is out of range"},
      {"uv index obj", "x.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n",
       "line 5: texture coordinate index 2"},
      {"missing mtl", "m.obj", "mtllib nope.mtl\nv 0 0 0\n", "m.obj:line 1: material library"},
      {"undefined material", "u.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl steel\nf 1 2 3\n",
       "u.obj:line 4: material 'steel' is not defined"},
      {"missing texture",
       "tx.obj",
       "mtllib tx.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl wood\nf 1 2 3\n",
       "tx.mtl:line 3: texture",
       {{"tx.mtl", "newmtl wood\nKd 1 1 1\nmap_Kd wood.png\n"}}},
      {"bad mtl",
       "bm.obj",
       "mtllib bm.mtl\nv 0 0 0\n",
       "bm.mtl:line 2: 'Kd': expected an RGB colour",
       {{"bm.mtl", "newmtl a\nKd red\n"}}},
      {"empty obj", "e.obj", "v 0 0 0\nv 1 0 0\n", "e.obj: empty mesh"},
      {"empty file", "z.obj", "", "z.obj: empty mesh"},
      {"garbage ply", "g.ply", "this is not a ply file\n", "g.ply:byte 0: not a PLY file"},
      {"truncated ply header", "h.ply", triangle_ply_ascii().substr(0, triangle_ply_ascii().find("element face")),
       "h.ply:line 6: the header has no 'end_header' line"},
      {"truncated ascii ply", "t.ply", triangle_ply_ascii().substr(0, triangle_ply_ascii().size() - 4),
       "t.ply:line 13: file ends in face 0 of 1 (truncated)"},
      {"truncated binary ply", "t.ply", bytes_str(triangle_ply_binary()).substr(0, 200),
       "t.ply:element 'vertex': 3 items cannot fit in the 31 bytes after the header (truncated file?)"},
      {"nan binary ply", "n.ply", bytes_str(triangle_ply_binary(2, nan)), "n.ply:byte 169: NaN coordinate in vertex 0"},
      {"nan ascii ply", "n.ply", triangle_ply_ascii("nan 0 0"), "n.ply:line 10: NaN coordinate in vertex 0"},
      {"denormal ascii ply", "d.ply", triangle_ply_ascii("1e-44 0 0"),
       "d.ply:line 10: coordinate 1e-44 in vertex 0 is below float's normal range"},
      {"index ply", "x.ply", triangle_ply_ascii("", 7),
       "x.ply:line 13: face 0: vertex index 7 is out of range (3 vertices)"},
      {"index binary ply", "x.ply", bytes_str(triangle_ply_binary(3)), "face 0: vertex index 3 is out of range"},
      {"index beyond any integer ply", "x.ply", ply_with_face("3 0 1 2.7e57"),
       "x.ply:line 13: face 0: vertex index 2.7e+57 is out of range (3 vertices)"},
      {"garbage gltf", "g.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [ {",
       "g.gltf:byte 44: not valid JSON"},
      {"not json gltf", "g.gltf", "PK\x03\x04", "g.gltf:byte 0: not a glTF file"},
      {"nan gltf", "n.gltf", triangle_gltf(nan_gltf),
       "n.gltf:JSON /meshes/0/primitives/0/attributes/POSITION: NaN position in element 0"},
      {"missing gltf texture", "mt.gltf", triangle_gltf(missing_tex), "mt.gltf:JSON /images/0/uri: image '"},
      {"truncated glb", "t.glb", bytes_str(glb).substr(0, glb.size() / 2), "t.glb"},
      {"garbage glb", "g.glb", "glTF\x02\0\0\0garbage", "g.glb"},
      {"unsupported", "m.stl", "solid x\n", "m.stl: unsupported input format"},
      // Issue 16, class 5: faces assimp asserts on, and other PLY headers that do not say what the data is.
      {"ply face of 0 indices", "f.ply", ply_with_face("0"), "f.ply:line 13: face 0 has 0 vertices (at least 3"},
      {"ply face of 2 indices", "f.ply", ply_with_face("2 0 1"), "f.ply:line 13: face 0 has 2 vertices"},
      {"binary ply face of 0 indices", "f.ply", binary_ply_face_count(0), "f.ply:byte 205: face 0 has 0 vertices"},
      {"ply vertices without z", "z.ply", erase(triangle_ply_ascii(), "property float z\n"),
       "z.ply:element 'vertex': vertices have no 'z' coordinate property"},
      {"ply without vertices", "v.ply", "ply\nformat ascii 1.0\nend_header\n", "v.ply:header: no 'vertex' element"},
      {"ply count beyond the file", "c.ply",
       replace(triangle_ply_ascii(), "element vertex 3", "element vertex 300000000"),
       "c.ply:element 'vertex': 300000000 items cannot fit"},
      {"ply float list count", "l.ply", replace(triangle_ply_ascii(), "list uchar int", "list float int"),
       "l.ply:element 'face': list 'vertex_indices' needs integer counts and indices"},
      {"ply huge face", "h.ply", ply_with_face("2000 " + repeat("0 ", 2000)),
       "h.ply:line 13: face 0 has 2000 vertices (at most 1024)"},
      {"ply NUL in a property name", "n.ply", replace(triangle_ply_ascii(), "float y", std::string("float \0y", 8)),
       "n.ply:line 5: byte 16 of the header line is not printable ASCII"},
      // Class 7: a huge OBJ polygon is refused at once.
      {"obj huge face", "h.obj", huge_face_obj(70000), "h.obj:line 70001: face with 70000 vertices (at most 65536"},
      // Class 8: GLB lengths are checked against the file before anything is allocated.
      {"glb chunk claims 4 GB", "c.glb", with_u32(bytes_str(glb), 12, 0xfffffff0u),
       "c.glb:byte 12: chunk 0 claims 4294967280 bytes"},
      {"glb header length", "h.glb", with_u32(bytes_str(glb), 8, 0xfffffff0u),
       "h.glb:byte 8: the header gives a length of 4294967280 bytes, the file has"},
      {"glb version 1", "v.glb", with_u32(bytes_str(glb), 4, 1), "v.glb:byte 4: GLB version 1"},
      // Class 14: glTF data that would be misread.
      {"gltf byteStride below the element", "s.gltf", edit_gltf("/bufferViews/0/byteStride", 8),
       "s.gltf:JSON /bufferViews/0/byteStride: byteStride 8 is smaller than the 12-byte elements of accessor 0"},
      {"gltf accessor beyond its view", "a.gltf", edit_gltf("/accessors/0/count", 4),
       "a.gltf:JSON /accessors/0: 4 elements need 48 bytes, buffer view 0 has 36"},
      {"gltf index beyond the vertices", "i.gltf",
       edit_gltf("/accessors/2",
                 nlohmann::json{{"bufferView", 2}, {"componentType", 5125}, {"count", 1}, {"type", "SCALAR"}}),
       "i.gltf:JSON /meshes/0/primitives/0/indices: index 0 is 65536, out of range (3 vertices)"},
      {"gltf metallic factor", "m.gltf", edit_gltf("/materials/0/pbrMetallicRoughness/metallicFactor", 1.5),
       "m.gltf:JSON /materials/0/pbrMetallicRoughness/metallicFactor: value 1.5 is outside [0, 1]"},
      {"gltf base colour factor", "b.gltf", edit_gltf("/materials/0/pbrMetallicRoughness/baseColorFactor/1", -0.5),
       "b.gltf:JSON /materials/0/pbrMetallicRoughness/baseColorFactor/1: value -0.5 is outside [0, 1]"},
      {"gltf emissive factor", "e.gltf", edit_gltf("/materials/0/emissiveFactor", nlohmann::json{1e39, 0, 0}),
       "e.gltf:JSON /materials/0/emissiveFactor/0"},
      {"gltf control character in a name", "n.gltf", edit_gltf("/nodes/0/name", "bell\x07"),
       "n.gltf:JSON /nodes/0/name: control character at byte 5 of the name"},
      {"gltf node cycle", "y.gltf", edit_gltf("/nodes/0/children", nlohmann::json{0}),
       "y.gltf:JSON /nodes/0/children/0: a node cannot be its own child"},
      {"gltf JSON nested too deep", "d.gltf",
       "{\"asset\": {\"version\": \"2.0\"}, \"extras\": " + repeat("[", 100000) + repeat("]", 100000) + "}",
       "d.gltf: JSON nested deeper than 64 levels"},
      {"gltf number beyond double", "h.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"scene\": 4e444}",
       "h.gltf: not valid JSON: number overflow parsing '4e444'"},
      {"gltf version 1", "o.gltf", edit_gltf("/asset/version", "1.0"),
       "o.gltf:JSON /asset/version: glTF version '1.0'"},
      {"gltf draco", "x.gltf", edit_gltf("/extensionsRequired", nlohmann::json{"KHR_draco_mesh_compression"}),
       "x.gltf:JSON /extensionsRequired/0: required extension 'KHR_draco_mesh_compression' is not supported"},
      // Class 14: MTL values a float cannot hold or a reflectance cannot be; names; zero normals.
      {"mtl Kd 1e39",
       "k.obj",
       "mtllib k.mtl\nv 0 0 0\n",
       "k.mtl:line 2: 'Kd': value '1e39' is out of float range",
       {{"k.mtl", "newmtl a\nKd 1e39 0 0\n"}}},
      {"mtl Kd above 1",
       "k.obj",
       "mtllib k.mtl\nv 0 0 0\n",
       "k.mtl:line 2: 'Kd': component 1.5 is above 1",
       {{"k.mtl", "newmtl a\nKd 1.5 0 0\n"}}},
      {"mtl Ke 1e39",
       "k.obj",
       "mtllib k.mtl\nv 0 0 0\n",
       "k.mtl:line 2: 'Ke': value '1e39' is out of float range",
       {{"k.mtl", "newmtl a\nKe 1e39\n"}}},
      {"mtl control character in a name",
       "k.obj",
       "mtllib k.mtl\nv 0 0 0\n",
       "k.mtl:line 1: 'newmtl': control character at byte 2 of the name",
       {{"k.mtl", "newmtl a\x1b[31m\n"}}},
      {"obj control character in a name", "c.obj", "o lamp\x01\n" + tri,
       "c.obj:line 1: 'o': control character at byte 5"},
      // Class 17: invalid UTF-8 in an OBJ name is bad input (3) with the line.
      {"obj invalid utf-8 object", "u.obj", "v 0 0 0\ng caf\xe9\n", "u.obj:line 2: 'g': invalid UTF-8 at byte 4"},
      {"obj invalid utf-8 material", "u.obj", "v 0 0 0\nusemtl \xff\xfe\n",
       "u.obj:line 2: 'usemtl': invalid UTF-8 at byte 1"},
      {"obj overlong utf-8", "u.obj", "o \xc0\xaf\n" + tri, "u.obj:line 1: 'o': invalid UTF-8 at byte 1"},
      {"mtl invalid utf-8 texture name",
       "t.obj",
       "mtllib t.mtl\n" + tri,
       "t.mtl:line 2: 'map_Kd' file name: invalid UTF-8 at byte 1",
       {{"t.mtl", "newmtl a\nmap_Kd \xaa.png\n"}}},
      {"gltf percent-encoded invalid utf-8 image", "p.gltf", gltf_with_image("%FF.png"),
       "p.gltf:JSON /images/0/uri: image file name: invalid UTF-8 at byte 1"},
      // Class 14: references out of the model's folder.
      {"obj mtllib outside", "o.obj", "mtllib ../../etc/passwd\n" + tri,
       "o.obj:line 1: material library '../../etc/passwd' is outside the model's folder"},
      {"obj mtllib absolute", "o.obj", "mtllib /etc/passwd\n" + tri,
       "o.obj:line 1: material library '/etc/passwd' is outside the model's folder"},
      {"mtl texture outside",
       "t.obj",
       "mtllib t.mtl\n" + tri,
       "t.mtl:line 2: texture '../secret.png' is outside the model's folder",
       {{"t.mtl", "newmtl a\nmap_Kd ../secret.png\n"}}},
      {"gltf buffer outside", "b.gltf", edit_gltf("/buffers/0/uri", "../../etc/passwd"),
       "b.gltf:JSON /buffers/0/uri: buffer '../../etc/passwd' is outside the model's folder"},
      {"gltf image outside", "i.gltf", gltf_with_image("../../etc/passwd"),
       "i.gltf:JSON /images/0/uri: image '../../etc/passwd' is outside the model's folder"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    std::string dir = fresh_dir("tool_bad");
    write_text(dir + "/" + c.file, c.content);
    std::set<std::string> inputs = {c.file};
    for (const auto& [name, text] : c.extra) {
      write_text(dir + "/" + name, text);
      inputs.insert(name);
    }
    ToolRun r = run(dir, dir + "/" + c.file + " -o " + dir + "/out.nyg");
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_EQ(r.out, "");
    // Progress lines may come first; the error is one line, the last.
    size_t last = r.err.rfind('\n', r.err.size() >= 2 ? r.err.size() - 2 : 0);
    std::string error_line = r.err.substr(last == std::string::npos ? 0 : last + 1);
    EXPECT_EQ(error_line.rfind("nytr-mesh: error: " + dir + "/", 0), 0u) << r.err;
    EXPECT_NE(error_line.find(c.expected), std::string::npos) << "expected '" << c.expected << "' in: " << r.err;
    size_t errors = 0;
    for (size_t at = r.err.find("nytr-mesh: error:"); at != std::string::npos;
         at = r.err.find("nytr-mesh: error:", at + 1))
      ++errors;
    EXPECT_EQ(errors, 1u) << r.err;
    expect_only(dir, inputs);
  }
}

TEST(MeshTool, UnreadableInputs) {
  std::string dir = fresh_dir("tool_unreadable");
  ToolRun r = run(dir, dir + "/nonexistent.obj -o " + dir + "/out.nyg");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("nonexistent.obj: no such file"), std::string::npos) << r.err;
  fs::create_directory(dir + "/adir.obj");
  r = run(dir, dir + "/adir.obj -o " + dir + "/out.nyg");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/out.nyg"));
}

TEST(MeshTool, UnwritableOutputExitsWith4) {
  std::string dir = fresh_dir("tool_unwritable");
  write_text(dir + "/cube.obj", cube_obj());
  ToolRun r = run(dir, dir + "/cube.obj -o " + dir + "/no/such/dir/out.nyg");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("out.nyg"), std::string::npos) << r.err;
  expect_only(dir, {"cube.obj"});
}

TEST(MeshTool, UsageErrorsExitWith2) {
  std::string dir = fresh_dir("tool_usage");
  write_text(dir + "/cube.obj", cube_obj());
  EXPECT_EQ(run(dir, dir + "/cube.obj -o " + dir + "/o.nyg --crease-angle 200").code, 2);
  EXPECT_EQ(run(dir, dir + "/cube.obj").code, 2);
  ToolRun r = run(dir, "--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--crease-angle"), std::string::npos);
}

// Issue 16, class 10: an output that is an input (by name, hard link or symbolic link) or that is
// not a .nyg is refused before anything is written, and the input is left as it was.
TEST(MeshTool, OutputThatIsAnInputIsRefused) {
  std::string dir = fresh_dir("tool_output_is_input");
  const std::string mtl = "newmtl red\nKd 1 0 0\n", obj = "mtllib m.mtl\nusemtl red\n" + cube_obj();
  write_text(dir + "/m.mtl", mtl);
  write_text(dir + "/x.obj", obj);
  fs::create_hard_link(dir + "/x.obj", dir + "/hard.nyg");
  fs::create_symlink(dir + "/x.obj", dir + "/soft.nyg");
  fs::create_hard_link(dir + "/m.mtl", dir + "/mtl_link.nyg");
  const std::set<std::string> files = {"m.mtl", "x.obj", "hard.nyg", "soft.nyg", "mtl_link.nyg"};
  struct Case {
    std::string output, expected;
  };
  for (const Case& c : std::vector<Case>{
           {"x.obj", "': the output must be a"},
           {"m.mtl", "': the output must be a"},
           {"X.OBJ", "': the output must be a"},
           {"hard.nyg", "' is the input '" + dir + "/x.obj' (the same file through a link)"},
           {"soft.nyg", "' is the input '" + dir + "/x.obj' (the same file through a link)"},
           {"mtl_link.nyg", "' is the input '" + dir + "/m.mtl' (the same file through a link)"},
       }) {
    SCOPED_TRACE(c.output);
    ToolRun r = run(dir, dir + "/x.obj -o " + dir + "/" + c.output);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("nytr-mesh: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("'" + dir + "/" + c.output + c.expected), std::string::npos) << r.err;
    EXPECT_EQ(slurp(dir + "/x.obj"), obj);
    EXPECT_EQ(slurp(dir + "/m.mtl"), mtl);
    expect_only(dir, files);
  }
  EXPECT_TRUE(fs::is_symlink(dir + "/soft.nyg"));
}

// Class 14: --allow-outside-files reads what the default refuses; a symbolic link inside the
// folder that points out of it counts as outside.
TEST(MeshTool, ReferencesOutsideTheModelFolder) {
  std::string root = fresh_dir("tool_outside");
  fs::create_directory(root + "/model");
  write_text(root + "/shared.mtl", "newmtl red\nKd 1 0 0\n");
  write_text(root + "/model/a.obj", "mtllib ../shared.mtl\nusemtl red\n" + cube_obj());
  ToolRun r = run(root, root + "/model/a.obj -o " + root + "/model/a.nyg");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("a.obj:line 1: material library '../shared.mtl' is outside the model's folder " + root +
                       "/model (nytr-mesh --allow-outside-files reads it)"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(root + "/model/a.nyg"));
  r = run(root, root + "/model/a.obj -o " + root + "/model/a.nyg --allow-outside-files -q");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nytr::geometry::GeometryFile::open(root + "/model/a.nyg").materials().at(0).name, "red");
  fs::remove(root + "/model/a.nyg");

  fs::create_symlink(root + "/shared.mtl", root + "/model/link.mtl");
  write_text(root + "/model/b.obj", "mtllib link.mtl\nusemtl red\n" + cube_obj());
  r = run(root, root + "/model/b.obj -o " + root + "/model/b.nyg");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("b.obj:line 1: material library 'link.mtl' is outside the model's folder"), std::string::npos)
      << r.err;
  // Sub-folders are inside.
  fs::create_directory(root + "/model/mat");
  write_text(root + "/model/mat/c.mtl", "newmtl red\nKd 1 0 0\n");
  write_text(root + "/model/c.obj", "mtllib mat/c.mtl\nusemtl red\n" + cube_obj());
  r = run(root, root + "/model/c.obj -o " + root + "/model/c.nyg -q");
  EXPECT_EQ(r.code, 0) << r.err;
}

// Class 14: a zero-length `vn` is not stored as a zero normal; its corners get computed normals.
TEST(MeshTool, ZeroNormalsAreComputedInstead) {
  std::string dir = fresh_dir("tool_zero_normal");
  write_text(dir + "/z.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nvn 0 0 1\nf 1//1 2//1 3//2\n");
  ToolRun r = run(dir, dir + "/z.obj -o " + dir + "/z.nyg");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: " + dir + "/z.obj:line 4: 'vn' of zero length"), std::string::npos) << r.err;
  nytr::geometry::GeometryFile f = nytr::geometry::GeometryFile::open(dir + "/z.nyg");
  ASSERT_NE(f.normals(), nullptr);
  for (uint32_t i = 0; i < f.vertex_count(); ++i) {
    const float* n = f.normals() + 3 * i;
    EXPECT_NEAR(n[2], 1.f, 1e-6f) << i;  // the face normal, +z
  }
}

// A `vn` of huge or tiny components is a direction all the same: stored at unit length (its
// length once overflowed to infinity and the normal was written as zero).
TEST(MeshTool, NormalsOfExtremeMagnitudeAreStoredAtUnitLength) {
  std::string dir = fresh_dir("tool_extreme_normal");
  write_text(dir + "/x.obj",
             "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 3e38 3e38\nvn 1e-30 0 1e-30\nvn 0 0 2e-41\nf 1//1 2//2 3//3\n");
  ToolRun r = run(dir, dir + "/x.obj -o " + dir + "/x.nyg -q");
  ASSERT_EQ(r.code, 0) << r.err;
  nytr::geometry::GeometryFile f = nytr::geometry::GeometryFile::open(dir + "/x.nyg");
  ASSERT_NE(f.normals(), nullptr);
  ASSERT_EQ(f.vertex_count(), 3u);
  const float h = std::sqrt(0.5f);
  const float want[3][3] = {{0, h, h}, {h, 0, h}, {0, 0, 1}};
  for (uint32_t i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(f.normals()[3 * i + k], want[i][k], 1e-6f) << i << " " << k;
}

// Class 7: polygon triangulation is bounded: a 60000-vertex comb (half its corners concave) and a
// 65536-vertex circle finish well within the run's timeout, with every triangle in the output.
TEST(MeshTool, LargePolygonsTriangulateInBoundedTime) {
  std::string dir = fresh_dir("tool_polygon");
  std::ostringstream comb;
  const int teeth = 15000;  // 4 corners per tooth
  for (int i = 0; i < teeth; ++i)
    comb << "v " << 2 * i << " 0 0\nv " << 2 * i << " 10 0\nv " << 2 * i + 1 << " 10 0\nv " << 2 * i + 1 << " 1 0\n";
  comb << "v " << 2 * teeth << " 1 0\nv " << 2 * teeth << " -1 0\nv 0 -1 0\nf";
  for (int i = 1; i <= 4 * teeth + 3; ++i) comb << " " << i;
  comb << "\n";
  write_text(dir + "/comb.obj", comb.str());
  write_text(dir + "/circle.obj", huge_face_obj(65536));
  for (const char* name : {"comb", "circle"}) {
    SCOPED_TRACE(name);
    const std::string in = dir + "/" + name + ".obj", out = dir + "/" + name + ".nyg";
    ToolRun r = run(dir, in + " -o " + out + " -q");
    if (r.code == 3) {  // refused as too complex: a clear error with the line, and nothing written
      EXPECT_NE(r.err.find("too complex to triangulate"), std::string::npos) << r.err;
      EXPECT_FALSE(fs::exists(out));
      continue;
    }
    ASSERT_EQ(r.code, 0) << r.err;
    nytr::geometry::GeometryFile f = nytr::geometry::GeometryFile::open(out);
    EXPECT_EQ(f.triangle_count(), std::string(name) == "comb" ? uint32_t(4 * teeth + 1) : 65534u);
  }
}

// Class 18: an interrupted run (SIGINT, SIGTERM) leaves no temporary and no output.
TEST(MeshTool, InterruptLeavesNoTemporary) {
  std::string dir = fresh_dir("tool_interrupt");
  write_text(dir + "/s.obj", sphere_obj(700, 700));
  int interrupted = 0;
  for (const char* sig : {"INT", "TERM"}) {
    SCOPED_TRACE(sig);
    // Signals at several moments of the run; whenever it lands, only the input is left.
    for (double delay : {0.2, 0.5, 1.0}) {
      std::ostringstream cmd;
      cmd << std::string(NYTR_MESH_EXE) << " -q " << dir << "/s.obj -o " << dir << "/s.nyg & pid=$!; sleep " << delay
          << "; kill -" << sig << " $pid; wait $pid; echo $? > " << dir << "/status.txt";
      std::system(("bash -c '" + cmd.str() + "'").c_str());
      const std::string status = slurp(dir + "/status.txt");
      fs::remove(dir + "/status.txt");
      if (status == "0\n") {  // finished before the signal
        fs::remove(dir + "/s.nyg");
        continue;
      }
      EXPECT_EQ(status, std::string(sig) == "INT" ? "130\n" : "143\n");
      expect_only(dir, {"s.obj"});
      ++interrupted;
    }
  }
  EXPECT_GE(interrupted, 4);  // most signals landed during the run, not after it
}
