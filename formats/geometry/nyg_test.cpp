#include "geometry/nyg.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "core/error.h"
#include "core/tool.h"

namespace fs = std::filesystem;
using namespace nytr;
using namespace nytr::geometry;

namespace {

MeshData sample_mesh(bool attributes = true) {
  MeshData m;
  m.positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, -2.5f};
  if (attributes) {
    m.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    m.uvs = {0, 0, 1, 0, 1, 1, 0, 1};
  }
  m.indices = {0, 1, 2, 0, 2, 3};
  m.triangle_object = {0, 1};
  m.triangle_material = {1, 0};
  m.object_names = {"floor", "wall \xc3\xa9"};  // UTF-8 is fine
  m.materials = {{"red", R"({"nodes":{"bsdf":{"type":"lambert","color":[0.8,0.1,0.1]}},"output":"bsdf"})"},
                 {"glass", R"({"nodes":{"g":{"type":"dielectric","ior":1.5}},"output":"g"})"}};
  m.source_path = "/data/quad.obj";
  m.source_hash = "0123456789abcdef";
  m.settings_json = R"({"crease_angle":30})";
  return m;
}

const SectionInfo& section(const GeometryFile& f, const std::string& name) {
  for (const SectionInfo& s : f.sections())
    if (s.name == name) return s;
  throw std::runtime_error("no section " + name);
}

// Offset of section `name` and of its table entry in an encoded file.
struct Located {
  uint64_t offset, entry;
};
Located locate(const std::vector<uint8_t>& bytes, const std::string& name) {
  GeometryFile f = GeometryFile::from_memory(bytes.data(), bytes.size());
  for (size_t i = 0; i < f.sections().size(); ++i)
    if (f.sections()[i].name == name) return {f.sections()[i].offset, 64 + 32 * i};
  throw std::runtime_error("no section " + name);
}

template <class T>
void poke(std::vector<uint8_t>& bytes, uint64_t at, T value) {
  ASSERT_LE(at + sizeof(T), bytes.size());
  std::memcpy(bytes.data() + at, &value, sizeof(T));
}

// The file must be refused with an InputError whose location and message contain the given texts.
void expect_refused(const std::vector<uint8_t>& bytes, const std::string& where, const std::string& message) {
  try {
    GeometryFile::from_memory(bytes.data(), bytes.size(), "bad.nyg");
    FAIL() << "accepted a file that should fail with '" << message << "'";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bad.nyg");
    EXPECT_NE(e.where().find(where), std::string::npos) << "where: " << e.where() << " (" << e.what() << ")";
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() / ("nyg_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(Nyg, RoundTripWithAllAttributes) {
  MeshData m = sample_mesh();
  fs::path p = temp_dir() / "quad.nyg";
  write_geometry(p.string(), m);
  GeometryFile f = GeometryFile::open(p.string());
  EXPECT_EQ(f.version(), kFormatVersion);
  EXPECT_EQ(f.path(), p.string());
  ASSERT_EQ(f.vertex_count(), 4u);
  ASSERT_EQ(f.triangle_count(), 2u);
  EXPECT_EQ(std::vector<float>(f.positions(), f.positions() + 12), m.positions);
  ASSERT_NE(f.normals(), nullptr);
  EXPECT_EQ(std::vector<float>(f.normals(), f.normals() + 12), m.normals);
  ASSERT_NE(f.uvs(), nullptr);
  EXPECT_EQ(std::vector<float>(f.uvs(), f.uvs() + 8), m.uvs);
  EXPECT_EQ(std::vector<uint32_t>(f.indices(), f.indices() + 6), m.indices);
  EXPECT_EQ(std::vector<uint32_t>(f.triangle_object(), f.triangle_object() + 2), m.triangle_object);
  EXPECT_EQ(std::vector<uint32_t>(f.triangle_material(), f.triangle_material() + 2), m.triangle_material);
  EXPECT_EQ(f.object_names(), m.object_names);
  ASSERT_EQ(f.materials().size(), 2u);
  EXPECT_EQ(f.materials()[1].name, "glass");
  EXPECT_EQ(f.materials()[1].tree_json, m.materials[1].tree_json);
  EXPECT_EQ(f.bounds().lo, Vec3(0, 0, -2.5f));
  EXPECT_EQ(f.bounds().hi, Vec3(1, 1, 0));
  EXPECT_EQ(f.source_path(), m.source_path);
  EXPECT_EQ(f.source_hash(), m.source_hash);
  EXPECT_EQ(f.settings_json(), m.settings_json);
  EXPECT_EQ(f.tool_version(), version_string());
  EXPECT_EQ(f.file_size(), fs::file_size(p));
  // Embree contract: aligned arrays, 16 zero bytes after the last vertex.
  EXPECT_EQ(reinterpret_cast<uintptr_t>(f.positions()) % 64, 0u);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(f.indices()) % 64, 0u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(f.positions()[12 + i], 0.f);
  for (const SectionInfo& s : f.sections()) EXPECT_EQ(s.offset % 64, 0u) << s.name;
  // Move-only, and the moved-to file still points at live memory.
  GeometryFile g = std::move(f);
  EXPECT_EQ(g.positions()[3], 1.f);
  fs::remove_all(p.parent_path());
}

TEST(Nyg, RoundTripWithoutOptionalSections) {
  MeshData m = sample_mesh(false);
  m.settings_json.clear();
  m.source_hash.clear();
  std::vector<uint8_t> bytes = encode_geometry(m);
  GeometryFile f = GeometryFile::from_memory(bytes.data(), bytes.size());
  EXPECT_EQ(f.normals(), nullptr);
  EXPECT_EQ(f.uvs(), nullptr);
  EXPECT_EQ(f.settings_json(), "{}");
  EXPECT_EQ(f.source_hash(), "");
  EXPECT_EQ(reinterpret_cast<uintptr_t>(f.positions()) % 64, 0u);
}

TEST(Nyg, EncodingIsDeterministic) { EXPECT_EQ(encode_geometry(sample_mesh()), encode_geometry(sample_mesh())); }

TEST(Nyg, MissingFileAndDirectory) {
  EXPECT_THROW(GeometryFile::open("/nonexistent/x.nyg"), InputError);
  EXPECT_THROW(GeometryFile::open("/"), InputError);
}

TEST(Nyg, WriterRefusesInvalidMeshesAndWritesNothing) {
  fs::path p = temp_dir() / "invalid.nyg";
  MeshData m = sample_mesh();
  m.indices[4] = 7;
  EXPECT_THROW(write_geometry(p.string(), m), RuntimeError);
  EXPECT_FALSE(fs::exists(p));
  m = sample_mesh();
  m.positions[0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(write_geometry(p.string(), m), RuntimeError);
  m = sample_mesh();
  m.object_names = {"a", "a"};
  EXPECT_THROW(write_geometry(p.string(), m), RuntimeError);
  m = sample_mesh();
  m.normals.pop_back();
  EXPECT_THROW(write_geometry(p.string(), m), RuntimeError);
  m = sample_mesh();
  m.materials[0].tree_json = "{\"nodes\":{}}";
  EXPECT_THROW(write_geometry(p.string(), m), RuntimeError);
  EXPECT_FALSE(fs::exists(p));
  for (auto& e : fs::directory_iterator(p.parent_path())) ADD_FAILURE() << "left behind " << e.path();
  fs::remove_all(p.parent_path());
}

TEST(Nyg, UnwritableOutputIsAnOutputError) {
  EXPECT_THROW(write_geometry("/nonexistent-dir/x.nyg", sample_mesh()), OutputError);
}

// --- Each validation rule, by corrupting a valid file. ---

class NygCorrupt : public ::testing::Test {
 protected:
  std::vector<uint8_t> good = encode_geometry(sample_mesh());
  std::vector<uint8_t> bytes = good;
};

TEST_F(NygCorrupt, EmptyAndTruncatedFiles) {
  expect_refused({}, "byte 0", "not a .nyg file");
  expect_refused(std::vector<uint8_t>(good.begin(), good.begin() + 5), "byte 5", "not a .nyg file");
  expect_refused(std::vector<uint8_t>(good.begin(), good.begin() + 40), "byte 40", "truncated");
  expect_refused(std::vector<uint8_t>(good.begin(), good.end() - 1), "byte 16", "truncated");
  bytes.push_back(0);
  expect_refused(bytes, "byte 16", "header says the file has");
}

TEST_F(NygCorrupt, MagicAndVersion) {
  bytes[3] = 'X';
  expect_refused(bytes, "byte 3", "bad magic number");
  bytes = good;
  poke<uint32_t>(bytes, 8, 2);
  expect_refused(bytes, "byte 8", "unsupported version 2");
  bytes = good;
  bytes[50] = 1;
  expect_refused(bytes, "byte 50", "reserved");
}

TEST_F(NygCorrupt, ZeroCounts) {
  poke<uint32_t>(bytes, 24, 0);
  expect_refused(bytes, "byte 24", "vertex count is 0");
}

TEST_F(NygCorrupt, SectionTableDoesNotFit) {
  poke<uint32_t>(bytes, 32, 1000000);
  expect_refused(bytes, "byte 32", "do not fit");
}

TEST_F(NygCorrupt, SectionOutsideFile) {
  Located l = locate(good, "indices");
  poke<uint64_t>(bytes, l.entry + 24, 1ull << 62);
  expect_refused(bytes, "section indices", "runs past the end");
  bytes = good;
  poke<uint64_t>(bytes, l.entry + 16, ~0ull << 6);
  expect_refused(bytes, "section indices", "runs past the end");
}

TEST_F(NygCorrupt, MisalignedSection) {
  Located l = locate(good, "normals");
  poke<uint64_t>(bytes, l.entry + 16, l.offset + 4);
  expect_refused(bytes, "section normals", "not 64-byte aligned");
}

TEST_F(NygCorrupt, OverlappingSections) {
  Located pos = locate(good, "positions"), nrm = locate(good, "normals");
  poke<uint64_t>(bytes, nrm.entry + 16, pos.offset);
  expect_refused(bytes, "section", "overlaps");
  bytes = good;
  poke<uint64_t>(bytes, nrm.entry + 16, 64);  // over the header and the table
  expect_refused(bytes, "section normals", "overlaps the section table");
}

TEST(NygPadding, SectionsMayNotUseThePaddingAfterPositions) {
  // Five vertices: 60 bytes of positions plus 16 padding bytes cross the next 64-byte boundary.
  MeshData m = sample_mesh();
  m.positions.insert(m.positions.end(), {0.5f, 0.5f, 0.f});
  m.normals.insert(m.normals.end(), {0, 0, 1});
  m.uvs.insert(m.uvs.end(), {0.5f, 0.5f});
  std::vector<uint8_t> bytes = encode_geometry(m);
  Located pos = locate(bytes, "positions"), nrm = locate(bytes, "normals");
  ASSERT_EQ(nrm.offset, pos.offset + 128);
  poke<uint64_t>(bytes, nrm.entry + 16, pos.offset + 64);  // bytes 60..75 are the padding
  expect_refused(bytes, "section normals", "overlaps the positions");
}

TEST_F(NygCorrupt, WrongShapeOfSection) {
  Located l = locate(good, "uvs");
  poke<uint32_t>(bytes, l.entry + 8, 3);
  expect_refused(bytes, "section uvs", "components");
  bytes = good;
  poke<uint32_t>(bytes, l.entry + 4, 2);
  expect_refused(bytes, "section uvs", "element type");
  bytes = good;
  poke<uint64_t>(bytes, l.entry + 24, 30);
  expect_refused(bytes, "section uvs", "size 30");
  bytes = good;
  l = locate(good, "triangle_object");
  poke<uint32_t>(bytes, l.entry + 12, 3);
  expect_refused(bytes, "section triangle_object", "count 3, expected 2");
}

TEST_F(NygCorrupt, MissingAndDuplicateSections) {
  Located l = locate(good, "triangle_material");
  poke<uint32_t>(bytes, l.entry, 99);  // unknown ids are skipped, so the section is now missing
  expect_refused(bytes, "section triangle_material", "missing");
  bytes = good;
  Located o = locate(good, "triangle_object");
  poke<uint32_t>(bytes, l.entry, 5);
  expect_refused(bytes, "section triangle_object", "twice");
  (void)o;
}

TEST_F(NygCorrupt, IndexOutOfRange) {
  Located l = locate(good, "indices");
  poke<uint32_t>(bytes, l.offset + 4 * 5, 4);
  expect_refused(bytes, "byte " + std::to_string(l.offset + 20) + " (section indices)",
                 "triangle 1 uses vertex 4 but there are 4 vertices");
}

TEST_F(NygCorrupt, ObjectAndMaterialIdsOutOfRange) {
  Located l = locate(good, "triangle_object");
  poke<uint32_t>(bytes, l.offset + 4, 2);
  expect_refused(bytes, "section triangle_object", "object id 2 but there are 2 objects");
  bytes = good;
  l = locate(good, "triangle_material");
  poke<uint32_t>(bytes, l.offset, 0xffffffffu);
  expect_refused(bytes, "section triangle_material", "material id 4294967295");
}

TEST_F(NygCorrupt, NonFiniteFloats) {
  Located l = locate(good, "positions");
  poke<float>(bytes, l.offset + 4 * 7, std::numeric_limits<float>::quiet_NaN());
  expect_refused(bytes, "byte " + std::to_string(l.offset + 28) + " (section positions)", "NaN value in element 2");
  bytes = good;
  l = locate(good, "normals");
  poke<float>(bytes, l.offset, -std::numeric_limits<float>::infinity());
  expect_refused(bytes, "section normals", "infinite");
  bytes = good;
  l = locate(good, "uvs");
  poke<float>(bytes, l.offset + 4, std::numeric_limits<float>::quiet_NaN());
  expect_refused(bytes, "section uvs", "NaN");
}

TEST_F(NygCorrupt, BoundsMustMatch) {
  Located l = locate(good, "bounds");
  poke<float>(bytes, l.offset + 12, 2.f);
  expect_refused(bytes, "section bounds", "differ from the positions' bounds");
}

TEST_F(NygCorrupt, Names) {
  Located l = locate(good, "object_names");
  // "floor": 4-byte length then the text.
  bytes[l.offset + 4 + 2] = 0;
  expect_refused(bytes, "byte " + std::to_string(l.offset + 6) + " (section object_names)", "NUL");
  bytes = good;
  bytes[l.offset + 4 + 2] = 0xff;
  expect_refused(bytes, "section object_names", "not valid UTF-8");
  bytes = good;
  poke<uint32_t>(bytes, l.offset, 1000);
  expect_refused(bytes, "section object_names", "runs past the end of the section");
  bytes = good;
  l = locate(good, "material_names");
  std::memcpy(&bytes[l.offset + 4], "gla", 3);  // "red" -> "gla": not a duplicate yet
  GeometryFile::from_memory(bytes.data(), bytes.size());
  l = locate(good, "material_names");
  poke<uint32_t>(bytes, locate(good, "material_names").entry + 12, 1);
  expect_refused(bytes, "section material_names", "stray bytes");
}

TEST_F(NygCorrupt, NamesWithControlCharacters) {
  // "floor" with an ESC, a DEL or a C1 CSI (U+009B, two bytes, replacing "oo"): names are printed.
  const Located l = locate(good, "object_names");
  for (const std::string& bad : {std::string("\x1b"), std::string("\x7f"), std::string("\xc2\x9b")}) {
    bytes = good;
    std::memcpy(&bytes[l.offset + 4 + 1], bad.data(), bad.size());
    expect_refused(bytes, "section object_names", "object name 0 contains a control character at byte 2");
  }
  bytes = good;
  std::memcpy(&bytes[l.offset + 4 + 1], "\xc2\xa0", 2);  // U+00A0, a no-break space, is printable
  EXPECT_NO_THROW(GeometryFile::from_memory(bytes.data(), bytes.size()));
}

TEST_F(NygCorrupt, MaterialCountsMustAgree) {
  Located names = locate(good, "material_names"), trees = locate(good, "materials");
  poke<uint32_t>(bytes, trees.entry + 12, 1);
  expect_refused(bytes, "section materials", "stray bytes");
  (void)names;
}

TEST_F(NygCorrupt, MaterialJson) {
  Located l = locate(good, "materials");
  bytes[l.offset + 4] = '[';  // the first tree's opening brace
  expect_refused(bytes, "section materials", "material 'red': not valid JSON");
  bytes = good;
  // {"nodes":{"bsdf":...},"output":"bsdf"} -> output names a node that does not exist.
  std::string tree = R"({"nodes":{"bsdf":{"type":"lambert","color":[0.8,0.1,0.1]}},"output":"bsdf"})";
  size_t at = tree.rfind("bsdf");
  bytes[l.offset + 4 + at] = 'X';
  expect_refused(bytes, "section materials", "'Xsdf' is not one of the nodes");
}

TEST_F(NygCorrupt, Provenance) {
  Located l = locate(good, "provenance");
  // source path "/data/quad.obj" (14 bytes), then the hash.
  bytes[l.offset + 4 + 14 + 4] = 'Z';
  expect_refused(bytes, "section provenance", "not 16 lower-case hex digits");
  bytes = good;
  bytes[l.offset + 4 + 14 + 4 + 16 + 4] = 'x';  // the settings' opening brace
  expect_refused(bytes, "section provenance", "not a JSON object");
}

TEST_F(NygCorrupt, UnknownSectionsAreSkipped) {
  Located l = locate(good, "uvs");
  poke<uint32_t>(bytes, l.entry, 1234);
  GeometryFile f = GeometryFile::from_memory(bytes.data(), bytes.size());
  EXPECT_EQ(f.uvs(), nullptr);
  EXPECT_EQ(section(f, "unknown").id, 1234u);
}
