// common/record_file.h — the layout shared by the record files of the global-illumination stages
// (.nyp photon maps, .nyi irradiance caches; formats/photons/SPEC.md, "Layout"): a 64-byte header,
// a table of fixed-size record arrays, the arrays (64-byte aligned, mmap-able and queried in place)
// and a JSON metadata block (what the file was made from). Header-only: each format adds its own
// record checks on top of validate_record_file.
#pragma once

#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/binary.h"
#include "core/error.h"

namespace nytr::formats {

inline constexpr uint64_t kRecordHeaderSize = 64;
inline constexpr uint64_t kRecordAlignment = 64;
inline constexpr uint64_t kRecordTableEntry = 16;  // u64 offset, u64 count

struct RecordFileLayout {
  uint32_t version = 0, record_size = 0;
  std::vector<uint64_t> offsets, counts;  // per array
  nlohmann::json metadata;
  uint64_t metadata_offset = 0;
};

inline uint64_t align_record(uint64_t x) { return (x + kRecordAlignment - 1) / kRecordAlignment * kRecordAlignment; }

// Bytes of a record file: `arrays[i]` holds counts[i] records of `record_size` bytes.
inline std::vector<uint8_t> encode_record_file(const uint8_t (&magic)[8], uint32_t version, uint32_t record_size,
                                               const std::vector<std::pair<const void*, uint64_t>>& arrays,
                                               const nlohmann::json& metadata) {
  const std::string meta = metadata.dump();
  uint64_t cursor = kRecordHeaderSize + kRecordTableEntry * arrays.size();
  std::vector<uint64_t> offsets;
  for (const auto& a : arrays) {
    cursor = align_record(cursor);
    offsets.push_back(cursor);
    cursor += a.second * record_size;
  }
  cursor = align_record(cursor);
  const uint64_t meta_offset = cursor;
  std::vector<uint8_t> out(meta_offset + meta.size(), 0);
  auto put32 = [&](uint64_t at, uint32_t x) { std::memcpy(out.data() + at, &x, 4); };
  auto put64 = [&](uint64_t at, uint64_t x) { std::memcpy(out.data() + at, &x, 8); };
  std::memcpy(out.data(), magic, 8);
  put32(8, version);
  put32(12, uint32_t(kRecordHeaderSize));
  put64(16, out.size());
  put32(24, uint32_t(arrays.size()));
  put32(28, record_size);
  put64(32, meta_offset);
  put64(40, meta.size());
  for (size_t i = 0; i < arrays.size(); ++i) {
    put64(kRecordHeaderSize + kRecordTableEntry * i, offsets[i]);
    put64(kRecordHeaderSize + kRecordTableEntry * i + 8, arrays[i].second);
    if (arrays[i].second) std::memcpy(out.data() + offsets[i], arrays[i].first, arrays[i].second * record_size);
  }
  std::memcpy(out.data() + meta_offset, meta.data(), meta.size());
  return out;
}

// Checks the shared layout: magic, version, header size, file size, array count and record size as
// the format expects, arrays aligned, in order, inside the file and not overlapping, padding zero,
// metadata a UTF-8 JSON object filling the rest of the file. Throws InputError through `v`.
inline RecordFileLayout validate_record_file(const ByteValidator& v, uint64_t n, const uint8_t (&magic)[8],
                                             const char* kind, uint32_t version, uint32_t arrays,
                                             uint32_t record_size) {
  const uint8_t* b = v.base;
  for (size_t i = 0; i < 8; ++i)
    if (i >= n || b[i] != magic[i])
      v.fail(
          i, nullptr,
          std::string(i >= n ? "file ends inside the magic number" : "bad magic number") + ": not a " + kind + " file");
  if (n < kRecordHeaderSize) v.fail(n, nullptr, "file ends inside the 64-byte header (truncated)");
  RecordFileLayout L;
  L.version = load_u32(b + 8);
  if (L.version != version)
    v.fail(8, nullptr,
           "unsupported version " + std::to_string(L.version) + " (this reader knows version " +
               std::to_string(version) + ")");
  if (load_u32(b + 12) != kRecordHeaderSize) v.fail(12, nullptr, "header size must be 64");
  const uint64_t size = load_u64(b + 16);
  if (size != n)
    v.fail(16, nullptr,
           "header says the file has " + std::to_string(size) + " bytes but it has " + std::to_string(n) +
               (n < size ? " (truncated)" : ""));
  if (load_u32(b + 24) != arrays)
    v.fail(24, nullptr, "array count " + std::to_string(load_u32(b + 24)) + ", expected " + std::to_string(arrays));
  L.record_size = load_u32(b + 28);
  if (L.record_size != record_size)
    v.fail(28, nullptr, "record size " + std::to_string(L.record_size) + ", expected " + std::to_string(record_size));
  L.metadata_offset = load_u64(b + 32);
  const uint64_t meta_size = load_u64(b + 40);
  for (uint64_t i = 48; i < kRecordHeaderSize; ++i)
    if (b[i] != 0) v.fail(i, nullptr, "reserved header byte is not zero");
  const uint64_t table_end = kRecordHeaderSize + kRecordTableEntry * arrays;
  if (table_end > n) v.fail(n, "array table", "file ends inside the array table (truncated)");
  uint64_t cursor = table_end;
  for (uint32_t i = 0; i < arrays; ++i) {
    const uint64_t at = kRecordHeaderSize + kRecordTableEntry * i;
    const uint64_t off = load_u64(b + at), count = load_u64(b + at + 8);
    if (off % kRecordAlignment != 0) v.fail(at, "array table", "array offset is not 64-byte aligned");
    if (off < cursor) v.fail(at, "array table", "array overlaps what comes before it");
    for (uint64_t k = cursor; k < off && k < n; ++k)
      if (b[k] != 0) v.fail(k, "padding", "padding byte is not zero");
    if (off > n || count > (n - off) / record_size)
      v.fail(at + 8, "array table",
             std::to_string(count) + " records at byte " + std::to_string(off) + " run past the end of the file");
    L.offsets.push_back(off);
    L.counts.push_back(count);
    cursor = off + count * record_size;
  }
  if (L.metadata_offset < cursor || L.metadata_offset > n)
    v.fail(32, "metadata", "metadata offset overlaps the arrays or lies outside the file");
  for (uint64_t k = cursor; k < L.metadata_offset; ++k)
    if (b[k] != 0) v.fail(k, "padding", "padding byte is not zero");
  if (meta_size != n - L.metadata_offset)
    v.fail(40, "metadata", "metadata size " + std::to_string(meta_size) + " does not reach the end of the file");
  size_t bad = find_bad_utf8(b + L.metadata_offset, meta_size);
  if (bad != std::string::npos) v.fail(L.metadata_offset + bad, "metadata", "metadata is not UTF-8 text");
  L.metadata = nlohmann::json::parse(b + L.metadata_offset, b + n, nullptr, false);
  if (L.metadata.is_discarded() || !L.metadata.is_object())
    v.fail(L.metadata_offset, "metadata", "metadata is not a JSON object");
  return L;
}

// Metadata fields every record file carries (SPEC.md "Metadata"); fails naming the key.
inline void check_record_metadata(const ByteValidator& v, const RecordFileLayout& L) {
  const nlohmann::json& m = L.metadata;
  auto need_string = [&](const char* key) {
    auto it = m.find(key);
    if (it == m.end() || !it->is_string())
      v.fail(L.metadata_offset, "metadata", std::string("/") + key + ": expected a string");
  };
  need_string("scene");
  need_string("scene_key");
  need_string("tool_version");
  need_string("content_hash");
  if (!is_hex16(m["scene_key"].get<std::string>()))
    v.fail(L.metadata_offset, "metadata", "/scene_key: expected 16 lower-case hex digits");
  if (!is_hex16(m["content_hash"].get<std::string>()))
    v.fail(L.metadata_offset, "metadata", "/content_hash: expected 16 lower-case hex digits");
  auto s = m.find("settings");
  if (s == m.end() || !s->is_object()) v.fail(L.metadata_offset, "metadata", "/settings: expected an object");
}

}  // namespace nytr::formats
