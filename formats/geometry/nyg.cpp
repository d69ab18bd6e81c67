#include "geometry/nyg.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <new>
#include <nlohmann/json.hpp>
#include <set>

#include "common/binary.h"
#include "core/check.h"
#include "core/error.h"
#include "core/file.h"
#include "core/json.h"
#include "core/mapped_file.h"
#include "core/tool.h"

static_assert(std::endian::native == std::endian::little,
              ".nyg is little-endian and the reader hands out its arrays in place");

namespace nytr::geometry {

using formats::find_bad_utf8;
using formats::is_hex16;
using formats::load_f32;
using formats::load_u32;
using formats::load_u64;
using formats::put_u32;

// Owns the bytes a GeometryFile points into: a read-only mapping, a 64-byte-aligned heap copy, or
// (for the writer's self-check) someone else's buffer.
// The file's bytes: mapped, or an aligned copy (core/mapped_file.h).
struct GeometryFile::Storage {
  explicit Storage(MappedFile f) : file(std::move(f)), data(file.data()), size(file.size()) {}
  MappedFile file;
  const uint8_t* data;
  size_t size;
};

namespace {

constexpr uint8_t kMagic[8] = {0x89, 'N', 'Y', 'G', '\r', '\n', 0x1a, '\n'};
constexpr uint64_t kHeaderSize = 64;
constexpr uint64_t kEntrySize = 32;
constexpr uint64_t kAlignment = 64;
constexpr uint64_t kPositionPadding = 16;

enum SectionId : uint32_t {
  kPositions = 1,
  kNormals = 2,
  kUvs = 3,
  kIndices = 4,
  kTriangleObject = 5,
  kTriangleMaterial = 6,
  kObjectNames = 7,
  kMaterialNames = 8,
  kMaterials = 9,
  kBounds = 10,
  kProvenance = 11,
};
constexpr uint32_t kLastKnownId = 11;

enum ElementType : uint32_t { kFloat32 = 1, kUint32 = 2, kStringTable = 3 };

struct SectionRule {
  const char* name;
  uint32_t type;
  uint32_t components;  // per element; 1 for string tables
  bool required;
};
// Indexed by SectionId.
constexpr SectionRule kRules[kLastKnownId + 1] = {
    {"unknown", 0, 0, false},
    {"positions", kFloat32, 3, true},
    {"normals", kFloat32, 3, false},
    {"uvs", kFloat32, 2, false},
    {"indices", kUint32, 3, true},
    {"triangle_object", kUint32, 1, true},
    {"triangle_material", kUint32, 1, true},
    {"object_names", kStringTable, 1, true},
    {"material_names", kStringTable, 1, true},
    {"materials", kStringTable, 1, true},
    {"bounds", kFloat32, 3, true},
    {"provenance", kStringTable, 1, true},
};

const char* section_name(uint32_t id) { return id <= kLastKnownId ? kRules[id].name : "unknown"; }

std::string vec_str(const float* v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.9g, %.9g, %.9g]", v[0], v[1], v[2]);
  return buf;
}

// Checks what docs/CONVENTIONS.md says every shade tree has; node types are the pbs module's
// business. Returns an empty string when fine.
std::string check_shade_tree(const std::string& text) {
  nlohmann::json j;
  try {
    j = parse_json(text, "tree");  // nesting and number range limited (core/json.h)
  } catch (const InputError& e) {
    return std::string("not valid JSON: ") + e.what();
  }
  if (!j.is_object()) return "expected a JSON object {\"nodes\": {...}, \"output\": \"name\"}";
  auto nodes = j.find("nodes");
  if (nodes == j.end() || !nodes->is_object() || nodes->empty()) return "expected a non-empty object at /nodes";
  for (auto it = nodes->begin(); it != nodes->end(); ++it) {
    if (!it->is_object()) return "/nodes/" + it.key() + ": expected an object";
    auto type = it->find("type");
    if (type == it->end() || !type->is_string()) return "/nodes/" + it.key() + "/type: expected a string";
  }
  auto output = j.find("output");
  if (output == j.end() || !output->is_string()) return "/output: expected the name of a node";
  if (!nodes->contains(output->get<std::string>()))
    return "/output: '" + output->get<std::string>() + "' is not one of the nodes";
  return {};
}

// The shared byte checks (common/binary.h) plus this format's own.
struct Validator : formats::ByteValidator {
  std::vector<std::string> strings(const SectionInfo& s) const {
    return ByteValidator::strings(s.offset, s.size, s.count, section_name(s.id));
  }

  void names(const SectionInfo& s, const std::vector<std::string>& list, const char* what) const {
    std::set<std::string> seen;
    for (size_t i = 0; i < list.size(); ++i) {
      if (list[i].empty())
        fail(s.offset, section_name(s.id), std::string(what) + " " + std::to_string(i) + " is empty");
      // Names are printed (nytr-info, messages): no C0 or C1 control character, no DEL.
      const std::string& n = list[i];
      for (size_t k = 0; k < n.size(); ++k) {
        const unsigned char c = static_cast<unsigned char>(n[k]);
        if (c < 0x20 || c == 0x7f || (c == 0xc2 && k + 1 < n.size() && static_cast<unsigned char>(n[k + 1]) < 0xa0))
          fail(s.offset, section_name(s.id),
               std::string(what) + " name " + std::to_string(i) + " contains a control character at byte " +
                   std::to_string(k + 1));
      }
      if (!seen.insert(list[i]).second)
        fail(s.offset, section_name(s.id), std::string(what) + " name '" + list[i] + "' appears twice");
    }
  }

  void finite(const SectionInfo& s) const {
    uint64_t n = uint64_t(s.count) * s.components;
    for (uint64_t i = 0; i < n; ++i) {
      float v = load_f32(base + s.offset + 4 * i);
      if (!std::isfinite(v))
        fail(s.offset + 4 * i, section_name(s.id),
             std::string(std::isnan(v) ? "NaN" : "infinite") + " value in element " + std::to_string(i / s.components));
    }
  }
};

}  // namespace

GeometryFile::GeometryFile(GeometryFile&&) noexcept = default;
GeometryFile& GeometryFile::operator=(GeometryFile&&) noexcept = default;
GeometryFile::~GeometryFile() = default;

GeometryFile GeometryFile::open(const std::string& path) {
  GeometryFile f;
  f.storage_ = std::make_unique<Storage>(MappedFile::map(path));
  f.path_ = path;
  f.validate();
  return f;
}

GeometryFile GeometryFile::from_memory(const void* data, size_t size, const std::string& name) {
  GeometryFile f;
  f.storage_ = std::make_unique<Storage>(MappedFile::copy(data, size));
  f.path_ = name;
  f.validate();
  return f;
}

void GeometryFile::validate() {
  const uint8_t* b = storage_->data;
  const uint64_t n = storage_->size;
  Validator v{{path_, b}};

  // Header.
  if (n < sizeof kMagic || std::memcmp(b, kMagic, sizeof kMagic) != 0) {
    for (size_t i = 0; i < sizeof kMagic; ++i)
      if (i >= n || b[i] != kMagic[i])
        v.fail(i, nullptr,
               i >= n ? "file ends inside the magic number: not a .nyg file" : "bad magic number: not a .nyg file");
  }
  if (n < kHeaderSize)
    v.fail(n, nullptr, "file ends inside the " + std::to_string(kHeaderSize) + "-byte header (truncated)");
  version_ = load_u32(b + 8);
  if (version_ != kFormatVersion)
    v.fail(8, nullptr,
           "unsupported version " + std::to_string(version_) + " (this reader knows version " +
               std::to_string(kFormatVersion) + ")");
  if (load_u32(b + 12) != kHeaderSize) v.fail(12, nullptr, "header size must be 64");
  file_size_ = load_u64(b + 16);
  if (file_size_ != n)
    v.fail(16, nullptr,
           "header says the file has " + std::to_string(file_size_) + " bytes but it has " + std::to_string(n) +
               (n < file_size_ ? " (truncated)" : ""));
  vertex_count_ = load_u32(b + 24);
  triangle_count_ = load_u32(b + 28);
  if (vertex_count_ == 0) v.fail(24, nullptr, "vertex count is 0");
  if (triangle_count_ == 0) v.fail(28, nullptr, "triangle count is 0");
  uint32_t section_count = load_u32(b + 32);
  if (load_u32(b + 36) != kEntrySize) v.fail(36, nullptr, "section entry size must be 32");
  uint64_t table = load_u64(b + 40);
  if (table != kHeaderSize) v.fail(40, nullptr, "section table must start at byte 64");
  for (uint64_t i = 48; i < kHeaderSize; ++i)
    if (b[i] != 0) v.fail(i, nullptr, "reserved header byte is not zero");
  if (section_count > (n - kHeaderSize) / kEntrySize)
    v.fail(32, nullptr, std::to_string(section_count) + " section table entries do not fit in the file");
  const uint64_t table_end = kHeaderSize + uint64_t(section_count) * kEntrySize;

  // Section table: each entry in bounds, aligned, of the right shape; extents must not overlap.
  const SectionInfo* found[kLastKnownId + 1] = {};
  sections_.clear();
  sections_.reserve(section_count);
  struct Extent {
    uint64_t begin, end;
    size_t entry;
  };
  std::vector<Extent> extents;
  for (uint32_t i = 0; i < section_count; ++i) {
    const uint8_t* e = b + kHeaderSize + uint64_t(i) * kEntrySize;
    const uint64_t at = kHeaderSize + uint64_t(i) * kEntrySize;
    SectionInfo s;
    s.id = load_u32(e);
    s.element_type = load_u32(e + 4);
    s.components = load_u32(e + 8);
    s.count = load_u32(e + 12);
    s.offset = load_u64(e + 16);
    s.size = load_u64(e + 24);
    s.name = section_name(s.id);
    const char* sec = s.name.c_str();
    if (s.offset % kAlignment != 0)
      v.fail(at + 16, sec, "offset " + std::to_string(s.offset) + " is not 64-byte aligned");
    if (s.offset > n || s.size > n - s.offset)
      v.fail(at + 24, sec,
             "section [" + std::to_string(s.offset) + ", +" + std::to_string(s.size) + ") runs past the end of the " +
                 std::to_string(n) + "-byte file");
    uint64_t extent_end = s.offset + s.size;
    if (s.id >= 1 && s.id <= kLastKnownId) {
      const SectionRule& r = kRules[s.id];
      if (found[s.id]) v.fail(at, sec, "section appears twice in the table");
      if (s.element_type != r.type)
        v.fail(at + 4, sec, "element type " + std::to_string(s.element_type) + ", expected " + std::to_string(r.type));
      if (s.components != r.components)
        v.fail(at + 8, sec, std::to_string(s.components) + " components, expected " + std::to_string(r.components));
      uint64_t expected_count = 0;
      switch (s.id) {
        case kPositions:
        case kNormals:
        case kUvs:
          expected_count = vertex_count_;
          break;
        case kIndices:
        case kTriangleObject:
        case kTriangleMaterial:
          expected_count = triangle_count_;
          break;
        case kBounds:
          expected_count = 2;
          break;
        case kProvenance:
          expected_count = 4;
          break;
        default:
          expected_count = s.count;
          break;  // name tables: checked against each other below
      }
      if (s.count != expected_count)
        v.fail(at + 12, sec, "count " + std::to_string(s.count) + ", expected " + std::to_string(expected_count));
      if (r.type != kStringTable && s.size != uint64_t(s.count) * r.components * 4)
        v.fail(at + 24, sec,
               "size " + std::to_string(s.size) + ", expected " + std::to_string(uint64_t(s.count) * r.components * 4));
      if (s.id == kPositions) {
        extent_end += kPositionPadding;
        if (extent_end > n) v.fail(at + 24, sec, "no room for the 16 padding bytes after the positions");
      }
    }
    sections_.push_back(s);
    if (s.id >= 1 && s.id <= kLastKnownId) found[s.id] = &sections_.back();
    if (extent_end > s.offset) extents.push_back({s.offset, extent_end, i});
  }
  std::sort(extents.begin(), extents.end(), [](const Extent& a, const Extent& c) { return a.begin < c.begin; });
  uint64_t prev_end = table_end;
  const char* prev_name = "section table";
  for (const Extent& x : extents) {
    const char* sec = sections_[x.entry].name.c_str();
    if (x.begin < prev_end)
      v.fail(
          x.begin, sec,
          std::string("section overlaps the ") + prev_name + " (which ends at byte " + std::to_string(prev_end) + ")");
    prev_end = x.end;
    prev_name = sec;
  }
  for (uint32_t id = 1; id <= kLastKnownId; ++id)
    if (kRules[id].required && !found[id])
      v.fail(32, kRules[id].name, "required section is missing from the section table");

  // Contents.
  auto ptr_f = [&](uint32_t id) { return found[id] ? reinterpret_cast<const float*>(b + found[id]->offset) : nullptr; };
  auto ptr_u = [&](uint32_t id) { return reinterpret_cast<const uint32_t*>(b + found[id]->offset); };
  for (uint32_t id : {kPositions, kNormals, kUvs, kBounds})
    if (found[id]) v.finite(*found[id]);
  positions_ = ptr_f(kPositions);
  normals_ = ptr_f(kNormals);
  uvs_ = ptr_f(kUvs);
  indices_ = ptr_u(kIndices);
  triangle_object_ = ptr_u(kTriangleObject);
  triangle_material_ = ptr_u(kTriangleMaterial);

  for (uint64_t i = 0; i < uint64_t(triangle_count_) * 3; ++i)
    if (indices_[i] >= vertex_count_)
      v.fail(found[kIndices]->offset + 4 * i, "indices",
             "triangle " + std::to_string(i / 3) + " uses vertex " + std::to_string(indices_[i]) + " but there are " +
                 std::to_string(vertex_count_) + " vertices");

  object_names_ = v.strings(*found[kObjectNames]);
  v.names(*found[kObjectNames], object_names_, "object");
  std::vector<std::string> material_names = v.strings(*found[kMaterialNames]);
  v.names(*found[kMaterialNames], material_names, "material");
  std::vector<std::string> trees = v.strings(*found[kMaterials]);
  if (trees.size() != material_names.size())
    v.fail(
        kHeaderSize + kEntrySize * (found[kMaterials] - sections_.data()) + 12, "materials",
        std::to_string(trees.size()) + " shade trees for " + std::to_string(material_names.size()) + " material names");
  materials_.clear();
  for (size_t i = 0; i < trees.size(); ++i) {
    std::string problem = check_shade_tree(trees[i]);
    if (!problem.empty())
      v.fail(found[kMaterials]->offset, "materials", "material '" + material_names[i] + "': " + problem);
    materials_.push_back({material_names[i], std::move(trees[i])});
  }
  for (uint32_t t = 0; t < triangle_count_; ++t) {
    if (triangle_object_[t] >= object_names_.size())
      v.fail(found[kTriangleObject]->offset + 4 * uint64_t(t), "triangle_object",
             "triangle " + std::to_string(t) + " has object id " + std::to_string(triangle_object_[t]) +
                 " but there are " + std::to_string(object_names_.size()) + " objects");
    if (triangle_material_[t] >= materials_.size())
      v.fail(found[kTriangleMaterial]->offset + 4 * uint64_t(t), "triangle_material",
             "triangle " + std::to_string(t) + " has material id " + std::to_string(triangle_material_[t]) +
                 " but there are " + std::to_string(materials_.size()) + " materials");
  }

  Bounds3 computed;
  for (uint32_t i = 0; i < vertex_count_; ++i)
    computed.extend(Vec3(positions_[3 * i], positions_[3 * i + 1], positions_[3 * i + 2]));
  const float* stored = ptr_f(kBounds);
  bounds_.lo = Vec3(stored[0], stored[1], stored[2]);
  bounds_.hi = Vec3(stored[3], stored[4], stored[5]);
  if (bounds_.lo != computed.lo || bounds_.hi != computed.hi)
    v.fail(found[kBounds]->offset, "bounds",
           "stored bounds " + vec_str(stored) + " - " + vec_str(stored + 3) + " differ from the positions' bounds " +
               vec_str(&computed.lo.x) + " - " + vec_str(&computed.hi.x));

  std::vector<std::string> prov = v.strings(*found[kProvenance]);
  source_path_ = prov[0];
  source_hash_ = prov[1];
  settings_json_ = prov[2];
  tool_version_ = prov[3];
  if (!source_hash_.empty() && !is_hex16(source_hash_))
    v.fail(found[kProvenance]->offset, "provenance",
           "source hash '" + source_hash_ + "' is not 16 lower-case hex digits");
  {
    nlohmann::json settings;
    try {
      settings = parse_json(settings_json_, "settings");
    } catch (const InputError&) {
      settings = nullptr;
    }
    if (!settings.is_object()) v.fail(found[kProvenance]->offset, "provenance", "build settings are not a JSON object");
  }
}

namespace {

[[noreturn]] void bad_mesh(const std::string& message) {
  throw RuntimeError("write_geometry: invalid mesh data: " + message);
}

}  // namespace

std::vector<uint8_t> encode_geometry(const MeshData& m) {
  if (m.positions.size() % 3 != 0) bad_mesh("positions are not a multiple of 3 floats");
  if (m.indices.size() % 3 != 0) bad_mesh("indices are not a multiple of 3");
  const uint64_t nv = m.positions.size() / 3, nt = m.indices.size() / 3;
  if (nv > std::numeric_limits<uint32_t>::max() || nt > std::numeric_limits<uint32_t>::max())
    bad_mesh("more than 2^32-1 vertices or triangles");
  if (!m.normals.empty() && m.normals.size() != m.positions.size()) bad_mesh("normals are not one per vertex");
  if (!m.uvs.empty() && m.uvs.size() != 2 * nv) bad_mesh("uvs are not one per vertex");
  if (m.triangle_object.size() != nt) bad_mesh("triangle_object is not one per triangle");
  if (m.triangle_material.size() != nt) bad_mesh("triangle_material is not one per triangle");

  Bounds3 bounds;
  for (uint64_t i = 0; i < nv; ++i)
    bounds.extend(Vec3(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]));
  const float bounds_data[6] = {bounds.lo.x, bounds.lo.y, bounds.lo.z, bounds.hi.x, bounds.hi.y, bounds.hi.z};

  std::vector<std::string> material_names, trees;
  for (const MaterialRecord& r : m.materials) {
    material_names.push_back(r.name);
    trees.push_back(r.tree_json);
  }
  const std::vector<uint8_t> objects = formats::encode_string_table(m.object_names),
                             names = formats::encode_string_table(material_names),
                             tree_bytes = formats::encode_string_table(trees),
                             provenance = formats::encode_string_table(
                                 {m.source_path, m.source_hash, m.settings_json.empty() ? "{}" : m.settings_json,
                                  version_string()});
  struct Out {
    uint32_t id, count;
    const void* data;
    uint64_t size;
  };
  std::vector<Out> sections = {{kPositions, uint32_t(nv), m.positions.data(), 12 * nv}};
  if (!m.normals.empty()) sections.push_back({kNormals, uint32_t(nv), m.normals.data(), 12 * nv});
  if (!m.uvs.empty()) sections.push_back({kUvs, uint32_t(nv), m.uvs.data(), 8 * nv});
  sections.push_back({kIndices, uint32_t(nt), m.indices.data(), 12 * nt});
  sections.push_back({kTriangleObject, uint32_t(nt), m.triangle_object.data(), 4 * nt});
  sections.push_back({kTriangleMaterial, uint32_t(nt), m.triangle_material.data(), 4 * nt});
  sections.push_back({kObjectNames, uint32_t(m.object_names.size()), objects.data(), objects.size()});
  sections.push_back({kMaterialNames, uint32_t(material_names.size()), names.data(), names.size()});
  sections.push_back({kMaterials, uint32_t(trees.size()), tree_bytes.data(), tree_bytes.size()});
  sections.push_back({kBounds, 2, bounds_data, sizeof bounds_data});
  sections.push_back({kProvenance, 4, provenance.data(), provenance.size()});

  auto align = [](uint64_t x) { return (x + kAlignment - 1) / kAlignment * kAlignment; };
  std::vector<uint64_t> offsets;
  uint64_t cursor = kHeaderSize + kEntrySize * sections.size();
  for (const Out& s : sections) {
    cursor = align(cursor);
    offsets.push_back(cursor);
    cursor += s.size + (s.id == kPositions ? kPositionPadding : 0);
  }
  std::vector<uint8_t> out(cursor, 0);
  auto put32 = [&](uint64_t at, uint32_t x) { std::memcpy(out.data() + at, &x, 4); };
  auto put64 = [&](uint64_t at, uint64_t x) { std::memcpy(out.data() + at, &x, 8); };
  std::memcpy(out.data(), kMagic, sizeof kMagic);
  put32(8, kFormatVersion);
  put32(12, kHeaderSize);
  put64(16, out.size());
  put32(24, uint32_t(nv));
  put32(28, uint32_t(nt));
  put32(32, uint32_t(sections.size()));
  put32(36, kEntrySize);
  put64(40, kHeaderSize);
  for (size_t i = 0; i < sections.size(); ++i) {
    const Out& s = sections[i];
    const SectionRule& r = kRules[s.id];
    uint64_t e = kHeaderSize + kEntrySize * i;
    put32(e, s.id);
    put32(e + 4, r.type);
    put32(e + 8, r.components);
    put32(e + 12, s.count);
    put64(e + 16, offsets[i]);
    put64(e + 24, s.size);
    if (s.size) std::memcpy(out.data() + offsets[i], s.data, s.size);
  }
  // The writer never writes what the reader would refuse: run the reader over the bytes.
  try {
    (void)GeometryFile::from_memory(out.data(), out.size(), "<mesh being written>");
  } catch (const InputError& e) {
    bad_mesh(e.what());
  }
  return out;
}

void write_geometry(const std::string& path, const MeshData& mesh) {
  AtomicOutput output(path);
  std::vector<uint8_t> bytes = encode_geometry(mesh);
  {
    std::ofstream f(output.temp_path(), std::ios::binary | std::ios::trunc);
    if (!f) throw OutputError(path, std::string("cannot create temporary file: ") + std::strerror(errno));
    f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    f.close();
    if (!f) throw OutputError(path, "write failed (disk full?)");
  }
  output.commit();
}

}  // namespace nytr::geometry
