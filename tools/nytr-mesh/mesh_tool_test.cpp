// Runs the real nytr-mesh binary: good input gives a clean stderr; each kind of bad input gives
// exit code 3, one error naming the file and place, and no output file.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "geometry/nyg.h"
#include "mesh_test_files.h"

namespace fs = std::filesystem;
using namespace nytr::mesh::testfiles;

namespace {

struct ToolRun {
  int code;
  std::string out, err;
};

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

ToolRun run(const std::string& dir, const std::string& args) {
  // timeout: a hang in an importer fails the test instead of blocking the suite.
  std::string cmd =
      "timeout 60 " + std::string(NYTR_MESH_EXE) + " " + args + " >" + dir + "/stdout.txt 2>" + dir + "/stderr.txt";
  int status = std::system(cmd.c_str());
  ToolRun r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir + "/stdout.txt"), slurp(dir + "/stderr.txt")};
  fs::remove(dir + "/stdout.txt");
  fs::remove(dir + "/stderr.txt");
  return r;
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
       "i.obj:line 3: 'v': coordinate out of float range"},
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
       "t.ply:byte 200: file ends in vertex"},
      {"nan binary ply", "n.ply", bytes_str(triangle_ply_binary(2, nan)), "n.ply:byte 169: NaN coordinate in vertex 0"},
      {"nan ascii ply", "n.ply", triangle_ply_ascii("nan 0 0"), "n.ply:line 10: NaN coordinate in vertex 0"},
      {"index ply", "x.ply", triangle_ply_ascii("", 7),
       "x.ply:line 13: face 0: vertex index 7 is out of range (3 vertices)"},
      {"index binary ply", "x.ply", bytes_str(triangle_ply_binary(3)), "face 0: vertex index 3 is out of range"},
      {"garbage gltf", "g.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [ {",
       "g.gltf:byte 44: not valid JSON"},
      {"not json gltf", "g.gltf", "PK\x03\x04", "g.gltf:byte 0: not a glTF file"},
      {"nan gltf", "n.gltf", triangle_gltf(nan_gltf), "NaN coordinate"},
      {"missing gltf texture", "mt.gltf", triangle_gltf(missing_tex), "mt.gltf:material 'gold': texture"},
      {"truncated glb", "t.glb", bytes_str(glb).substr(0, glb.size() / 2), "t.glb"},
      {"garbage glb", "g.glb", "glTF\x02\0\0\0garbage", "g.glb"},
      {"unsupported", "m.stl", "solid x\n", "m.stl: unsupported input format"},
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
