#include "irradiance/nyi.h"

#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>

#include "common/binary.h"
#include "common/record_file.h"
#include "core/error.h"
#include "core/file.h"
#include "core/tool.h"

static_assert(std::endian::native == std::endian::little, ".nyi is little-endian and is read in place");

namespace nytr::irradiance {

namespace {

constexpr uint8_t kMagic[8] = {0x89, 'N', 'Y', 'I', '\r', '\n', 0x1a, '\n'};

void check_records(const formats::ByteValidator& v, const Record* r, uint64_t n, uint64_t offset) {
  for (uint64_t i = 0; i < n; ++i) {
    const uint64_t at = offset + i * sizeof(Record);
    const float* f = reinterpret_cast<const float*>(&r[i]);
    const std::string who = "record " + std::to_string(i);
    for (size_t k = 0; k < sizeof(Record) / 4; ++k)
      if (!std::isfinite(f[k])) v.fail(at + 4 * k, "records", who + ": a value is not finite");
    if (std::abs(glm::length(r[i].normal()) - 1.f) > 1e-3f)
      v.fail(at + 12, "records", who + ": normal is not a unit vector");
    for (int c = 0; c < 3; ++c)
      if (r[i].E[c] < 0.f) v.fail(at + 24 + 4 * c, "records", who + ": negative irradiance");
    if (!(r[i].radius > 0.f)) v.fail(at + 36, "records", who + ": validity radius is not positive");
  }
}

}  // namespace

std::vector<uint8_t> encode_cache(const std::vector<Record>& records, const CacheInfo& info) {
  nlohmann::json meta = {{"scene", info.scene},
                         {"scene_key", info.scene_key},
                         {"settings", info.settings},
                         {"tool_version", version_string()},
                         {"content_hash", hash_hex(hash_bytes(records.data(), records.size() * sizeof(Record)))}};
  std::vector<uint8_t> out =
      formats::encode_record_file(kMagic, kFormatVersion, sizeof(Record), {{records.data(), records.size()}}, meta);
  try {
    (void)CacheFile::from_memory(out.data(), out.size(), "<irradiance cache being written>");
  } catch (const InputError& e) {
    throw RuntimeError(std::string("write_cache: invalid records: ") + e.what());
  }
  return out;
}

void write_cache(const std::string& path, const std::vector<Record>& records, const CacheInfo& info) {
  AtomicOutput output(path);
  std::vector<uint8_t> bytes = encode_cache(records, info);
  {
    std::ofstream f(output.temp_path(), std::ios::binary | std::ios::trunc);
    if (!f) throw OutputError(path, std::string("cannot create temporary file: ") + std::strerror(errno));
    f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    f.close();
    if (!f) throw OutputError(path, "write failed (disk full?)");
  }
  output.commit();
}

CacheFile::CacheFile(CacheFile&&) noexcept = default;
CacheFile& CacheFile::operator=(CacheFile&&) noexcept = default;
CacheFile::~CacheFile() = default;

CacheFile CacheFile::open(const std::string& path) {
  CacheFile f;
  f.file_ = std::make_unique<MappedFile>(MappedFile::map(path));
  f.path_ = path;
  f.validate();
  return f;
}

CacheFile CacheFile::from_memory(const void* data, size_t size, const std::string& name) {
  CacheFile f;
  f.file_ = std::make_unique<MappedFile>(MappedFile::copy(data, size));
  f.path_ = name;
  f.validate();
  return f;
}

void CacheFile::validate() {
  const uint8_t* b = file_->data();
  file_size_ = file_->size();
  formats::ByteValidator v{path_, b};
  formats::RecordFileLayout L =
      formats::validate_record_file(v, file_size_, kMagic, ".nyi", kFormatVersion, 1, sizeof(Record));
  version_ = L.version;
  formats::check_record_metadata(v, L);
  const nlohmann::json& m = L.metadata;
  info_.scene = m["scene"].get<std::string>();
  info_.scene_key = m["scene_key"].get<std::string>();
  info_.settings = m["settings"];
  info_.tool_version = m["tool_version"].get<std::string>();
  records_ = reinterpret_cast<const Record*>(b + L.offsets[0]);
  count_ = L.counts[0];
  check_records(v, records_, count_, L.offsets[0]);
  const std::string h = hash_hex(hash_bytes(records_, count_ * sizeof(Record)));
  if (h != m["content_hash"].get<std::string>())
    v.fail(L.offsets[0], "records",
           "the records' content hash " + h + " differs from the recorded " + m["content_hash"].get<std::string>() +
               " (corrupted file)");
}

void CacheFile::require_scene(const std::string& scene_key) const {
  if (info_.scene_key != scene_key)
    throw InputError(path_, "metadata /scene_key",
                     "irradiance cache baked for another scene (key " + info_.scene_key + ", scene '" + info_.scene +
                         "'); this scene's key is " + scene_key + ": bake it again with nytr-irradiance");
}

}  // namespace nytr::irradiance
