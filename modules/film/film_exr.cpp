// The film's OpenEXR file (DESIGN.md §5) and its reader.
#include <ImathBox.h>
#include <ImfBoxAttribute.h>
#include <ImfChannelList.h>
#include <ImfCompressionAttribute.h>
#include <ImfDoubleAttribute.h>
#include <ImfFloatAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfInputPart.h>
#include <ImfIntAttribute.h>
#include <ImfLineOrderAttribute.h>
#include <ImfMultiPartInputFile.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfStringAttribute.h>
#include <ImfStringVectorAttribute.h>
#include <ImfThreading.h>
#include <ImfVecAttribute.h>
#include <fcntl.h>
#include <half.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <thread>
#include <unordered_map>

#include "core/check.h"
#include "core/error.h"
#include "core/file.h"
#include "core/json.h"
#include "core/log.h"
#include "film/effect_frame.h"
#include "film/film.h"
#include "film/film_internal.h"

namespace nytr::film {

namespace {

constexpr int kCryptoRanks = 6;                          // the specification's suggested default: 3 RGBA layers
constexpr int kBandRows = 64;                            // scanlines converted and handed to OpenEXR at a time, at most
constexpr size_t kBandPixels = size_t(kBandRows) * 256;  // ... and about this many pixels

// OpenEXR compresses and decompresses the line blocks of one call in parallel on its own thread
// pool (a band of 64 lines is 4 ZIP blocks); size it to the machine once.
void use_all_cores_for_exr() {
  static const bool done = [] {
    Imf::setGlobalThreadCount(int(std::max(1u, std::thread::hardware_concurrency())));
    return true;
  }();
  (void)done;
}

// An Imf::OStream on a FILE* that remembers any failure: OpenEXR writes the line-offset table in
// ~OutputFile, where it swallows exceptions, so the caller checks failed() after closing.
class FileOStream : public Imf::OStream {
 public:
  explicit FileOStream(const std::string& path) : Imf::OStream(path.c_str()) {
    file_ = std::fopen(path.c_str(), "wb");
    if (!file_) error_ = std::strerror(errno);
  }
  ~FileOStream() override {
    if (file_) std::fclose(file_);
  }
  bool is_open() const { return file_ != nullptr; }
  const std::string& error() const { return error_; }

  void write(const char c[], int n) override {
    if (!error_.empty()) throw std::runtime_error(error_);
    if (std::fwrite(c, 1, size_t(n), file_) != size_t(n)) fail();
  }
  uint64_t tellp() override {
    off_t p = ftello(file_);
    if (p < 0) fail();
    return uint64_t(p);
  }
  void seekp(uint64_t pos) override {
    if (fseeko(file_, off_t(pos), SEEK_SET) != 0) fail();
  }
  // Flushes and closes; returns false (with error()) if anything failed since opening.
  bool close() {
    if (file_) {
      if (std::fclose(file_) != 0 && error_.empty()) error_ = std::strerror(errno);
      file_ = nullptr;
    }
    return error_.empty();
  }

 private:
  [[noreturn]] void fail() {
    if (error_.empty()) error_ = std::strerror(errno);
    throw std::runtime_error(error_);
  }
  std::string error_;
  FILE* file_ = nullptr;
};

const std::set<std::string>& reserved_attribute_names() {
  static const std::set<std::string> names = {
      "channels",           "compression",        "dataWindow", "displayWindow", "lineOrder", "pixelAspectRatio",
      "screenWindowCenter", "screenWindowWidth",  "tiles",      "type",          "name",      "version",
      "chunkCount",         "maxSamplesPerPixel", "view",       "multiView"};
  return names;
}

// Adds the caller's attributes to `header`; UsageError for a name that is empty, reserved by
// OpenEXR, already in the header (nytr's own) or given twice.
void insert_attributes(Imf::Header& header, const std::vector<Film::Attribute>& attributes) {
  const auto& reserved = reserved_attribute_names();
  std::set<std::string> given;
  for (const Film::Attribute& a : attributes) {
    if (a.name.empty() || reserved.count(a.name) || header.find(a.name) != header.end() || !given.insert(a.name).second)
      throw UsageError("film: EXR attribute name '" + a.name + "' is empty, reserved by OpenEXR or nytr, or repeated");
    if (const auto* s = std::get_if<std::string>(&a.value))
      header.insert(a.name, Imf::StringAttribute(*s));
    else if (const auto* d = std::get_if<double>(&a.value))
      header.insert(a.name, Imf::DoubleAttribute(*d));
    else
      header.insert(a.name, Imf::IntAttribute(std::get<int>(a.value)));
  }
  // How this run's PNG preview was made (replacing the value of a frame the caller copied from).
  header.insert("nytr/preview", Imf::StringAttribute(preview_description(preview_settings())));
}

// Writes `path` through AtomicOutput: write(stream) puts the OpenEXR file on the stream; any failure
// is an OutputError naming the path, and nothing is left under it.
template <class Write, class BeforeCommit = void (*)(const std::string&)>
void write_exr_atomically(
    const std::string& path, const Write& write, const BeforeCommit& before_commit = [](const std::string&) {}) {
  AtomicOutput out(path);
  {
    FileOStream stream(out.temp_path());
    if (!stream.is_open()) throw OutputError(path, "cannot create temporary file: " + stream.error());
    try {
      write(stream);
    } catch (const std::exception& e) {
      throw OutputError(path,
                        std::string("cannot write OpenEXR: ") + (stream.error().empty() ? e.what() : stream.error()));
    }
    if (!stream.close()) throw OutputError(path, "cannot write OpenEXR: " + stream.error());
  }
  before_commit(out.temp_path());  // e.g. the effect sidecar, stamped with the finished file
  out.commit();
}

std::string json_text(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

// Per id of one kind (objects or materials): its name and Cryptomatte hash, names given by the
// caller or made up for ids beyond the list.
class IdNames {
 public:
  IdNames(const std::vector<std::string>& names, std::string fallback_prefix)
      : names_(names), prefix_(std::move(fallback_prefix)) {
    hashes_.reserve(names.size());
    for (const auto& n : names) hashes_.push_back(cryptomatte_hash(n));
  }
  std::string name(uint32_t id) const { return id < names_.size() ? names_[id] : prefix_ + std::to_string(id); }
  uint32_t hash(uint32_t id) {
    if (id < hashes_.size()) return hashes_[id];
    auto it = extra_.find(id);
    if (it == extra_.end()) it = extra_.emplace(id, cryptomatte_hash(name(id))).first;
    return it->second;
  }
  // name -> hex of the id float, for every listed name and every extra id seen.
  nlohmann::json manifest() {
    nlohmann::json m = nlohmann::json::object();
    for (size_t i = 0; i < names_.size(); ++i) m[names_[i]] = cryptomatte_manifest_hex(hashes_[i]);
    for (const auto& [id, h] : extra_) m[name(id)] = cryptomatte_manifest_hex(h);
    return m;
  }

 private:
  const std::vector<std::string>& names_;
  std::string prefix_;
  std::vector<uint32_t> hashes_;
  std::unordered_map<uint32_t, uint32_t> extra_;
};

// The Cryptomatte ranks of one pixel: ids of equal names merged (the specification combines
// them), most coverage first, ties to the smaller hash; missing ranks are (0, 0).
void crypto_ranks(const IdEntry* begin, const IdEntry* end, uint64_t samples, IdNames& names, float* out) {
  struct H {
    uint32_t hash;
    uint64_t count;
  };
  H small[16];
  std::vector<H> big;
  size_t n = size_t(end - begin);
  H* h = n <= 16 ? small : (big.resize(n), big.data());
  size_t m = 0;
  for (const IdEntry* e = begin; e != end; ++e) {
    uint32_t hash = names.hash(e->id);
    size_t k = 0;
    while (k < m && h[k].hash != hash) ++k;
    if (k == m) h[m++] = H{hash, 0};
    h[k].count += e->count;
  }
  std::sort(h, h + m, [](const H& a, const H& b) { return a.count != b.count ? a.count > b.count : a.hash < b.hash; });
  for (int r = 0; r < kCryptoRanks; ++r) {
    if (size_t(r) < m) {
      out[2 * r] = cryptomatte_id_float(h[r].hash);
      out[2 * r + 1] = float(double(h[r].count) / double(samples));
    } else {
      out[2 * r] = 0.f;
      out[2 * r + 1] = 0.f;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The effect part (film/effect_frame.h): channel names and types, and the slices that map them
// onto EffectFrame's arrays — one table for the writer and the reader.

struct EffectChannel {
  std::string name;
  Imf::PixelType type;
  size_t offset;  // in EffectPixel, or for light groups in the group block of a pixel
  bool group;
};

std::vector<EffectChannel> effect_channels(const std::vector<std::string>& light_groups) {
  std::vector<EffectChannel> c;
  const char* rgb[3] = {".R", ".G", ".B"};
  const char* xyz[3] = {".X", ".Y", ".Z"};
  for (int k = 0; k < 3; ++k)
    c.push_back({std::string(1, "RGB"[k]), Imf::FLOAT, offsetof(EffectPixel, rgb) + 4 * k, false});
  c.push_back({"A", Imf::FLOAT, offsetof(EffectPixel, alpha), false});
  c.push_back({"depth.Z", Imf::FLOAT, offsetof(EffectPixel, depth), false});
  for (int k = 0; k < 3; ++k)
    c.push_back({std::string("P") + xyz[k], Imf::FLOAT, offsetof(EffectPixel, P) + 4 * k, false});
  c.push_back({"IndexOB.X", Imf::UINT, offsetof(EffectPixel, object_id), false});
  c.push_back({"IndexMA.X", Imf::UINT, offsetof(EffectPixel, material_id), false});
  for (int k = 0; k < 3; ++k)
    c.push_back({std::string("N") + xyz[k], Imf::HALF, offsetof(EffectPixel, N) + 2 * k, false});
  for (int k = 0; k < 3; ++k)
    c.push_back({std::string("emission") + rgb[k], Imf::HALF, offsetof(EffectPixel, emission) + 2 * k, false});
  for (size_t l = 0; l < 6; ++l)
    for (int k = 0; k < 3; ++k)
      c.push_back(
          {std::string(kEffectLayers[l]) + rgb[k], Imf::HALF, offsetof(EffectPixel, fx) + 2 * (3 * l + k), false});
  for (size_t g = 0; g < light_groups.size(); ++g)
    for (int k = 0; k < 3; ++k) c.push_back({"light." + light_groups[g] + rgb[k], Imf::HALF, 2 * (3 * g + k), true});
  return c;
}

// Slices over `f`'s arrays (sized already) for the data window `dw`.
Imf::FrameBuffer effect_framebuffer(EffectFrame& f, const Imath::Box2i& dw) {
  Imf::FrameBuffer fb;
  const size_t w = size_t(f.width), G = f.light_groups.size();
  for (const EffectChannel& c : effect_channels(f.light_groups)) {
    char* base;
    size_t xs;
    if (c.group) {
      base = reinterpret_cast<char*>(f.groups.data()) + c.offset;
      xs = 6 * G;
    } else {
      base = reinterpret_cast<char*>(f.pixels.data()) + c.offset;
      xs = sizeof(EffectPixel);
    }
    // Slice origin: the address of pixel (0, 0) of the data window's coordinate system.
    char* origin = base - ptrdiff_t(dw.min.x) * ptrdiff_t(xs) - ptrdiff_t(dw.min.y) * ptrdiff_t(xs * w);
    fb.insert(c.name, Imf::Slice(c.type, origin, xs, xs * w));
  }
  return fb;
}

// The effect sidecar (formats/frame/SPEC.md, "The effect sidecar"): a fixed header, the light
// groups' names as JSON, then the EffectPixel array and the group halves as in memory.
constexpr char kSidecarMagic[8] = {'n', 'y', 't', 'r', '.', 'f', 'x', '2'};
constexpr size_t kTokenChars = 32;
struct SidecarHeader {
  char magic[8];
  uint32_t width, height;
  uint32_t pixel_bytes;  // sizeof(EffectPixel)
  uint32_t names_bytes;  // the light groups' JSON array that follows
  char token[kTokenChars];
  uint64_t group_count;
  uint64_t frame_bytes;    // the frame file's size ...
  int64_t frame_mtime_ns;  // ... and modification time when the sidecar was written
};
static_assert(sizeof(SidecarHeader) == 80);
// Where the records start: after the header and the names, zero-padded to 8 bytes, so that they
// are read in place from a mapping of the file.
size_t sidecar_records_offset(size_t names_bytes) { return (sizeof(SidecarHeader) + names_bytes + 7) & ~size_t(7); }
static_assert(sizeof(EffectPixel) % 8 == 0 && alignof(EffectPixel) <= 8);

// The frame file's size and modification time (ns), false if it cannot be stat'ed.
bool frame_stamp(const std::string& path, uint64_t& bytes, int64_t& mtime_ns) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return false;
  bytes = uint64_t(st.st_size);
  mtime_ns = int64_t(st.st_mtim.tv_sec) * 1000000000 + int64_t(st.st_mtim.tv_nsec);
  return true;
}
static_assert(std::endian::native == std::endian::little, "the sidecar is little-endian, as the host");

// A fresh random identity shared by a frame and its sidecar.
std::string new_sidecar_token() {
  std::random_device rd;
  std::string t;
  static const char* hex = "0123456789abcdef";
  for (size_t i = 0; i < kTokenChars / 8; ++i) {
    uint32_t v = rd();
    for (int k = 0; k < 8; ++k, v >>= 4) t.push_back(hex[v & 15u]);
  }
  return t;
}

// Writes the sidecar `path` (to the temporary `temp`) of the frame written to `frame_temp`.
void write_sidecar(const std::string& temp, const std::string& path, const EffectFrame& f, const std::string& token,
                   const std::string& frame_temp) {
  SidecarHeader h{};
  if (!frame_stamp(frame_temp, h.frame_bytes, h.frame_mtime_ns))
    throw OutputError(path, std::string("cannot stat the frame: ") + std::strerror(errno));
  FILE* file = std::fopen(temp.c_str(), "wb");
  if (!file) throw OutputError(path, std::string("cannot create temporary file: ") + std::strerror(errno));
  const std::string names = json_text(nlohmann::json(f.light_groups));
  std::memcpy(h.magic, kSidecarMagic, sizeof h.magic);
  h.width = uint32_t(f.width);
  h.height = uint32_t(f.height);
  h.pixel_bytes = uint32_t(sizeof(EffectPixel));
  h.names_bytes = uint32_t(names.size());
  std::memcpy(h.token, token.data(), kTokenChars);
  h.group_count = f.light_groups.size();
  const char zeros[8] = {};
  const size_t pad = sidecar_records_offset(names.size()) - sizeof h - names.size();
  bool ok = std::fwrite(&h, sizeof h, 1, file) == 1 && std::fwrite(names.data(), 1, names.size(), file) == names.size();
  ok = ok && std::fwrite(zeros, 1, pad, file) == pad;
  // fwrite's buffer may not be null even for a count of 0 (a frame without light groups).
  ok = ok && (f.pixels.size() == 0 ||
              std::fwrite(f.pixels.data(), sizeof(EffectPixel), f.pixels.size(), file) == f.pixels.size());
  ok = ok && (f.groups.size() == 0 ||
              std::fwrite(f.groups.data(), sizeof(uint16_t), f.groups.size(), file) == f.groups.size());
  const std::string error = ok ? "" : std::strerror(errno);
  if (std::fclose(file) != 0 && ok) throw OutputError(path, std::string("cannot write: ") + std::strerror(errno));
  if (!ok) throw OutputError(path, "cannot write: " + error);
}

// The record from the sidecar of `frame_path` when it belongs to the frame (same token, size and
// light groups, complete), viewed in place in a copy-on-write mapping of the file (nothing is copied
// until a page is touched, and then by the kernel from its page cache); otherwise false, with a
// warning when a sidecar was there but refused.
bool read_sidecar(const std::string& frame_path, const Imf::Header& header, EffectFrame& f) {
  const std::string path = effect_sidecar_path(frame_path);
  const auto* token = header.findTypedAttribute<Imf::StringAttribute>("nytr/effect_sidecar");
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  auto refuse = [&](const std::string& why) {
    ::close(fd);
    log::warn(path + ": not used (" + why + "); reading " + frame_path + " instead");
    return false;
  };
  struct stat st;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) return refuse("not a regular file");
  if (!token || token->value().size() != kTokenChars) return refuse("the frame names no sidecar");
  SidecarHeader h{};
  if (::pread(fd, &h, sizeof h, 0) != ssize_t(sizeof h) || std::memcmp(h.magic, kSidecarMagic, sizeof h.magic) != 0)
    return refuse("not an effect sidecar of this version");
  uint64_t frame_bytes = 0;
  int64_t frame_mtime = 0;
  if (std::memcmp(h.token, token->value().data(), kTokenChars) != 0 ||
      !frame_stamp(frame_path, frame_bytes, frame_mtime) || frame_bytes != h.frame_bytes ||
      frame_mtime != h.frame_mtime_ns)
    return refuse("stale: written with another frame, or the frame was rewritten since");
  const Imath::Box2i dw = header.dataWindow();
  const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, hh = int64_t(dw.max.y) - dw.min.y + 1;
  if (h.pixel_bytes != sizeof(EffectPixel) || int64_t(h.width) != w || int64_t(h.height) != hh ||
      h.names_bytes > (1u << 20) || h.group_count != f.light_groups.size())
    return refuse("its size or layout differs from the frame's");
  const size_t n = size_t(w) * size_t(hh), records = sidecar_records_offset(h.names_bytes);
  const uint64_t expected = records + n * sizeof(EffectPixel) + n * 3 * h.group_count * 2;
  if (uint64_t(st.st_size) != expected) return refuse("truncated or too long");
  std::string names(h.names_bytes, '\0');
  if (::pread(fd, names.data(), names.size(), sizeof h) != ssize_t(names.size()) ||
      names != json_text(nlohmann::json(f.light_groups)))
    return refuse("its light groups differ from the frame's");
  void* map = ::mmap(nullptr, size_t(expected), PROT_READ | PROT_WRITE, MAP_PRIVATE, fd, 0);
  if (map == MAP_FAILED) return refuse(std::string("cannot be mapped: ") + std::strerror(errno));
  ::close(fd);  // the mapping stays
  const size_t bytes = size_t(expected);
  std::shared_ptr<void> mapping(map, [bytes](void* p) { ::munmap(p, bytes); });
  char* base = static_cast<char*>(map);
  f.pixels.view(mapping, reinterpret_cast<EffectPixel*>(base + records), n);
  f.groups.view(mapping, reinterpret_cast<uint16_t*>(base + records + n * sizeof(EffectPixel)), n * 3 * h.group_count);
  f.width = int(w);
  f.height = int(hh);
  f.has_breakdown = true;
  return true;
}

}  // namespace

std::string effect_sidecar_path(const std::string& frame_path) { return frame_path + ".nyfx"; }

uint16_t float_to_half(float f) { return half(f).bits(); }

void Film::write_exr(const std::string& path, const std::vector<std::string>& object_names,
                     const std::vector<std::string>& material_names, const std::vector<Attribute>& attributes) const {
  use_all_cores_for_exr();
  const int w = rect_.width();
  Imath::Box2i display(Imath::V2i(0, 0), Imath::V2i(layout_.width - 1, layout_.height - 1));
  Imath::Box2i data(Imath::V2i(rect_.x0, rect_.y0), Imath::V2i(rect_.x1 - 1, rect_.y1 - 1));
  Imf::Header header(display, data, 1.f, Imath::V2f(0, 0), 1.f, Imf::INCREASING_Y, Imf::ZIP_COMPRESSION);

  // Channel order of the per-pixel value array below; OpenEXR sorts the names in the file.
  std::vector<std::string> names = {"R",   "G",   "B",   "A",   "depth.Z",  "P.X",      "P.Y",
                                    "P.Z", "N.X", "N.Y", "N.Z", "albedo.R", "albedo.G", "albedo.B"};
  for (const char* layer : {"direct", "indirect", "emission"})
    for (const char* c : {".R", ".G", ".B"}) names.push_back(std::string(layer) + c);
  for (const auto& g : layout_.light_groups)
    for (const char* c : {".R", ".G", ".B"}) names.push_back("light." + g + c);
  if (layout_.effect_channels)
    for (const char* f : slot::fx_names)
      for (const char* c : {".R", ".G", ".B"}) names.push_back(std::string(f) + c);
  [[maybe_unused]] const size_t extra_first = names.size();
  for (const auto& e : extra_names_)
    for (const char* c : {".R", ".G", ".B"}) names.push_back(e + c);
  [[maybe_unused]] const size_t crypto_first = names.size();
  for (const char* layer : {"CryptoObject", "CryptoMaterial"})
    for (int l = 0; l < kCryptoRanks / 2; ++l)
      for (const char* c : {".R", ".G", ".B", ".A"}) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%s%02d%s", layer, l, c);
        names.push_back(buf);
      }
  const size_t nf = names.size();
  const std::vector<std::string> uint_names = {"IndexOB.X", "IndexMA.X"};
  for (const auto& n : names) header.channels().insert(n, Imf::Channel(Imf::FLOAT));
  for (const auto& n : uint_names) header.channels().insert(n, Imf::Channel(Imf::UINT));

  // Cryptomatte metadata, with manifests covering every listed name and any unnamed id in use.
  IdNames objects(object_names, "object"), materials(material_names, "material");
  for (const IdList& l : objects_)
    for (const IdEntry& e : l) objects.hash(e.id);
  for (const IdList& l : materials_)
    for (const IdEntry& e : l) materials.hash(e.id);
  auto crypto_meta = [&](const std::string& layer, IdNames& ids) {
    std::string prefix = "cryptomatte/" + cryptomatte_layer_key(layer) + "/";
    header.insert(prefix + "name", Imf::StringAttribute(layer));
    header.insert(prefix + "hash", Imf::StringAttribute("MurmurHash3_32"));
    header.insert(prefix + "conversion", Imf::StringAttribute("uint32_to_float32"));
    header.insert(prefix + "manifest", Imf::StringAttribute(json_text(ids.manifest())));
  };
  crypto_meta("CryptoObject", objects);
  crypto_meta("CryptoMaterial", materials);
  header.insert("nytr/object_names", Imf::StringAttribute(json_text(nlohmann::json(object_names))));
  header.insert("nytr/material_names", Imf::StringAttribute(json_text(nlohmann::json(material_names))));

  insert_attributes(header, attributes);
  // The light groups in the film's order (the effect reader's channel order), unless the caller
  // recorded them (nytr-render does, from the same list).
  if (header.find("nytr/light_groups") == header.end())
    header.insert("nytr/light_groups", Imf::StringAttribute(json_text(nlohmann::json(layout_.light_groups))));

  // Part 0's pixels, converted a band of rows at a time; `part` is an OutputFile or an OutputPart.
  auto write_frame_part = [&](auto& part) {
    // A band holds about kBandPixels pixels, never more rows than the image has: the buffers'
    // size follows the pixel count, not the width (a 65536 x 1 image needs one row, not 64).
    const int band_rows = std::clamp(int(kBandPixels / size_t(std::max(w, 1))), 1, std::min(kBandRows, rect_.height()));
    std::vector<float> fbuf(nf * size_t(w) * size_t(band_rows));
    std::vector<uint32_t> ubuf(2 * size_t(w) * size_t(band_rows));
    std::vector<float> v(nf);
    for (int yb = rect_.y0; yb < rect_.y1; yb += band_rows) {
      const int rows = std::min(band_rows, rect_.y1 - yb);
      const size_t plane = size_t(w) * size_t(rows);
      for (int y = yb; y < yb + rows; ++y) {
        for (int x = rect_.x0; x < rect_.x1; ++x) {
          const size_t i = index(x, y);
          const double* d = &sums_[i * stride_];
          const uint64_t n = counts_[2 * i], hits = counts_[2 * i + 1];
          const double inv_n = n ? 1.0 / double(n) : 0.0, inv_h = hits ? 1.0 / double(hits) : 0.0;
          size_t c = 0;
          auto mean = [&](size_t s, double inv) { v[c++] = float(d[s] * inv); };
          for (size_t k = 0; k < 4; ++k) mean(slot::L + k, inv_n);  // R G B, then alpha (slot 3)
          v[c++] = hits ? float(d[slot::depth] * inv_h) : kInfinity;
          for (size_t k = 0; k < 9; ++k) mean(slot::P + k, inv_h);  // P, N, albedo are contiguous
          for (size_t s : {slot::direct, slot::indirect, slot::emission})
            for (size_t k = 0; k < 3; ++k) mean(s + k, inv_n);
          for (size_t k = 0; k < 3 * layout_.light_groups.size(); ++k) mean(slot::light_groups + k, inv_n);
          if (layout_.effect_channels)
            for (size_t k = 0; k < 3 * slot::fx_count; ++k)
              mean(slot::fx_base(layout_) + k, k >= 3 * (slot::fx_count - 1) ? inv_h : inv_n);
          NYTR_DCHECK(c == extra_first);
          for (size_t e = 0; e < extra_names_.size(); ++e) {
            const Color& px =
                extra_pixels_[(e * size_t(rect_.height()) + size_t(y - rect_.y0)) * size_t(w) + size_t(x - rect_.x0)];
            for (int k = 0; k < 3; ++k) v[c++] = px[k];
          }
          NYTR_DCHECK(c == crypto_first);
          crypto_ranks(objects_[i].begin(), objects_[i].end(), n, objects, &v[c]);
          crypto_ranks(materials_[i].begin(), materials_[i].end(), n, materials, &v[c + 2 * kCryptoRanks]);
          const size_t p = size_t(y - yb) * size_t(w) + size_t(x - rect_.x0);
          for (size_t k = 0; k < nf; ++k) fbuf[k * plane + p] = v[k];
          ubuf[p] = majority_id(objects_[i].begin(), objects_[i].end(), n, hits);
          ubuf[plane + p] = majority_id(materials_[i].begin(), materials_[i].end(), n, hits);
        }
      }
      Imf::FrameBuffer fb;
      const Imath::V2i origin(rect_.x0, yb);
      for (size_t k = 0; k < nf; ++k)
        fb.insert(names[k], Imf::Slice::Make(Imf::FLOAT, &fbuf[k * plane], origin, w, rows));
      for (size_t k = 0; k < 2; ++k)
        fb.insert(uint_names[k], Imf::Slice::Make(Imf::UINT, &ubuf[k * plane], origin, w, rows));
      part.setFrameBuffer(fb);
      part.writePixels(rows);
    }
  };

  // One part always: Blender's compositor (3.4) crashes on multi-part files. A frame with the
  // effect channels is uncompressed, so that path C's re-run reads the channels it needs by copying
  // (read_effect_frame), not by inflating every channel of the frame.
  auto write = [&](FileOStream& stream) {
    Imf::OutputFile file(stream, header);
    write_frame_part(file);
  };
  if (!layout_.effect_channels) return write_exr_atomically(path, write);
  header.compression() = Imf::NO_COMPRESSION;
  // The effect record beside it (path C reads that instead of the channels), bound to this frame
  // by a fresh token and the frame file's size and time; both are renamed into place at the end.
  const std::string token = new_sidecar_token();
  header.insert("nytr/effect_sidecar", Imf::StringAttribute(token));
  AtomicOutput sidecar(effect_sidecar_path(path));
  write_exr_atomically(path, write, [&](const std::string& frame_temp) {
    write_sidecar(sidecar.temp_path(), sidecar.target(), effect_frame(), token, frame_temp);
    sidecar.commit();
  });
}

// ---------------------------------------------------------------------------------------------
// Reading

namespace {

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
std::string number_text(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", double(v));
  return buf;
}

const char* compression_name(Imf::Compression c) {
  switch (c) {
    case Imf::NO_COMPRESSION:
      return "none";
    case Imf::RLE_COMPRESSION:
      return "rle";
    case Imf::ZIPS_COMPRESSION:
      return "zips";
    case Imf::ZIP_COMPRESSION:
      return "zip";
    case Imf::PIZ_COMPRESSION:
      return "piz";
    case Imf::PXR24_COMPRESSION:
      return "pxr24";
    case Imf::B44_COMPRESSION:
      return "b44";
    case Imf::B44A_COMPRESSION:
      return "b44a";
    case Imf::DWAA_COMPRESSION:
      return "dwaa";
    case Imf::DWAB_COMPRESSION:
      return "dwab";
    default:
      return "unknown";
  }
}

// The header attribute as text, or false for types not worth printing (the channel list).
bool attribute_text(const Imf::Attribute& a, std::string& out) {
  if (auto* s = dynamic_cast<const Imf::StringAttribute*>(&a))
    out = s->value();
  else if (auto* d = dynamic_cast<const Imf::DoubleAttribute*>(&a))
    out = number_text(d->value());
  else if (auto* f = dynamic_cast<const Imf::FloatAttribute*>(&a))
    out = number_text(f->value());
  else if (auto* i = dynamic_cast<const Imf::IntAttribute*>(&a))
    out = std::to_string(i->value());
  else if (auto* v = dynamic_cast<const Imf::V2iAttribute*>(&a))
    out = std::to_string(v->value().x) + " " + std::to_string(v->value().y);
  else if (auto* v2 = dynamic_cast<const Imf::V2fAttribute*>(&a))
    out = number_text(v2->value().x) + " " + number_text(v2->value().y);
  else if (auto* b = dynamic_cast<const Imf::Box2iAttribute*>(&a))
    out = std::to_string(b->value().min.x) + " " + std::to_string(b->value().min.y) + " " +
          std::to_string(b->value().max.x) + " " + std::to_string(b->value().max.y);
  else if (auto* c = dynamic_cast<const Imf::CompressionAttribute*>(&a))
    out = compression_name(c->value());
  else if (auto* l = dynamic_cast<const Imf::LineOrderAttribute*>(&a))
    out = l->value() == Imf::INCREASING_Y ? "increasingY" : l->value() == Imf::DECREASING_Y ? "decreasingY" : "randomY";
  else if (auto* sv = dynamic_cast<const Imf::StringVectorAttribute*>(&a))
    out = json_text(nlohmann::json(sv->value()));
  else
    return false;
  return true;
}

void read_attributes(const Imf::Header& header, std::map<std::string, std::string>& out) {
  for (auto it = header.begin(); it != header.end(); ++it) {
    std::string text;
    if (attribute_text(it.attribute(), text)) out[it.name()] = std::move(text);
  }
}

}  // namespace

ExrImage read_exr(const std::string& path) {
  check_exr_bounds(path);  // a regular file (OpenEXR would block on a FIFO) whose header fits in it
  ExrImage img;
  try {
    use_all_cores_for_exr();
    Imf::InputFile file(path.c_str());
    const Imf::Header& header = file.header();
    const Imath::Box2i dw = header.dataWindow();
    const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, h = int64_t(dw.max.y) - dw.min.y + 1;
    if (w <= 0 || h <= 0) throw InputError(path, "", "empty data window");
    size_t channels = 0;
    for (auto it = header.channels().begin(); it != header.channels().end(); ++it) ++channels;
    // Refuse sizes no real frame has before allocating for them (a hostile header).
    if (w > (1 << 20) || h > (1 << 20) || double(w) * double(h) * double(channels) * 4.0 > double(int64_t(1) << 36))
      throw InputError(path, "",
                       "image of " + std::to_string(w) + "x" + std::to_string(h) + " pixels and " +
                           std::to_string(channels) + " channels is too large");
    img.width = int(w);
    img.height = int(h);
    const size_t n = size_t(w) * size_t(h);
    Imf::FrameBuffer fb;
    for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
      const std::string name = it.name();
      const Imf::Channel& c = it.channel();
      if (c.xSampling != 1 || c.ySampling != 1)
        throw InputError(path, "channel " + name, "subsampled channels are not supported");
      if (c.type == Imf::UINT) {
        auto& u = img.uint_channels[name];
        u.resize(n);
        fb.insert(name, Imf::Slice::Make(Imf::UINT, u.data(), dw));
      } else {
        auto& f = img.channels[name];
        f.resize(n);
        fb.insert(name, Imf::Slice::Make(Imf::FLOAT, f.data(), dw));
      }
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    for (const auto& [name, u] : img.uint_channels) {
      auto& f = img.channels[name];
      f.resize(n);
      for (size_t i = 0; i < n; ++i) f[i] = float(u[i]);
    }
    read_attributes(header, img.attributes);
    if (header.hasName()) {
      Imf::MultiPartInputFile parts(path.c_str());
      for (int p = 0; p < parts.parts(); ++p)
        img.parts.push_back(parts.header(p).hasName() ? parts.header(p).name() : std::string());
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path, "", std::string("not a readable OpenEXR file: ") + e.what());
  }
  return img;
}

ExrHeader read_exr_header(const std::string& path) {
  check_exr_bounds(path);  // a regular file (OpenEXR would block on a FIFO) whose header fits in it
  ExrHeader h;
  try {
    Imf::MultiPartInputFile file(path.c_str());
    const Imf::Header& header = file.header(0);
    const Imath::Box2i dw = header.dataWindow();
    const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, ht = int64_t(dw.max.y) - dw.min.y + 1;
    if (w <= 0 || ht <= 0 || w > (1 << 20) || ht > (1 << 20))
      throw InputError(path, "", "data window of " + std::to_string(w) + "x" + std::to_string(ht) + " pixels");
    h.width = int(w);
    h.height = int(ht);
    for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
      h.channels.push_back(it.name());
      if (it.channel().type == Imf::UINT) h.uint_channels.push_back(it.name());
    }
    read_attributes(header, h.attributes);
    if (header.hasName())
      for (int p = 0; p < file.parts(); ++p)
        h.parts.push_back(file.header(p).hasName() ? file.header(p).name() : std::string());
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path, "", std::string("not a readable OpenEXR file: ") + e.what());
  }
  return h;
}

namespace {

// An uncompressed scanline file's channels `names` into planes of n values each (float bits, or
// uint), from the raw line data: OpenEXR's generic per-value conversion into slices takes seconds
// for a 1920x1080 frame, the copy a fraction of one. False (nothing promised about `planes`) for a
// compressed or subsampled file, a line of an unexpected size, or a big-endian host: the caller
// then reads through the slices.
bool read_raw_planes(Imf::InputFile& file, const std::vector<std::string>& names, BigVector<uint32_t>& planes,
                     size_t n) {
  const Imf::Header& h = file.header();
  if (std::endian::native != std::endian::little || h.compression() != Imf::NO_COMPRESSION) return false;
  const Imath::Box2i dw = h.dataWindow();
  const size_t w = size_t(int64_t(dw.max.x) - dw.min.x + 1);
  struct Column {
    size_t offset;
    Imf::PixelType type;
  };
  std::map<std::string, Column> columns;
  size_t line = 0;
  for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
    if (it.channel().xSampling != 1 || it.channel().ySampling != 1) return false;
    columns[it.name()] = Column{line, it.channel().type};
    line += (it.channel().type == Imf::HALF ? 2 : 4) * w;
  }
  std::vector<const Column*> of(names.size());
  for (size_t k = 0; k < names.size(); ++k) {
    auto c = columns.find(names[k]);
    if (c == columns.end()) return false;
    of[k] = &c->second;
  }
  for (int y = dw.min.y; y <= dw.max.y; ++y) {
    const char* data = nullptr;
    int size = 0;
    file.rawPixelData(y, data, size);
    if (size < 0 || size_t(size) != line) return false;
    const size_t row = size_t(y - dw.min.y) * w;
    for (size_t k = 0; k < names.size(); ++k) {
      uint32_t* dst = &planes[k * n + row];
      const char* src = data + of[k]->offset;
      if (of[k]->type == Imf::HALF) {
        for (size_t x = 0; x < w; ++x) {
          uint16_t bits;
          std::memcpy(&bits, src + 2 * x, 2);
          dst[x] = std::bit_cast<uint32_t>(half_to_float(bits));
        }
      } else {
        std::memcpy(dst, src, 4 * w);  // FLOAT or UINT, little-endian as the file
      }
    }
  }
  return true;
}

// The effect record from a single-part frame (what Film::write_exr writes: uncompressed with the
// effect channels): the channels of effect_channels() read straight into the record's arrays,
// OpenEXR converting FLOAT to the record's HALF fields. Light groups in the order of the header's
// nytr/light_groups (else sorted from the channel names). fx.* may be missing (has_breakdown =
// false), the others may not; frames from before the ids were renamed for Blender (id.object,
// id.material) are read too.
EffectFrame effect_frame_from_single_part(const std::string& path) {
  Imf::InputFile file(path.c_str());
  const Imf::Header& h = file.header();
  const Imath::Box2i dw = h.dataWindow();
  const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, hh = int64_t(dw.max.y) - dw.min.y + 1;
  if (w <= 0 || hh <= 0 || w > (1 << 20) || hh > (1 << 20) ||
      double(w) * double(hh) * (sizeof(EffectPixel) + 6.0 * 16) > double(int64_t(1) << 36))
    throw InputError(path, "",
                     "data window of " + std::to_string(w) + "x" + std::to_string(hh) + " pixels is not a frame's");
  EffectFrame f;
  f.width = int(w);
  f.height = int(hh);
  read_attributes(h, f.attributes);
  std::vector<std::string> groups;
  bool listed = false;
  if (const auto* a = h.findTypedAttribute<Imf::StringAttribute>("nytr/light_groups")) {
    nlohmann::json g = nlohmann::json::parse(a->value(), nullptr, false);
    if (g.is_array() && std::all_of(g.begin(), g.end(), [](const nlohmann::json& x) { return x.is_string(); })) {
      groups = g.get<std::vector<std::string>>();
      listed = true;
    }
  }
  if (!listed) {
    std::set<std::string> names;
    for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
      const std::string name = it.name();
      if (name.starts_with("light.") && name.ends_with(".R")) names.insert(name.substr(6, name.size() - 8));
    }
    groups.assign(names.begin(), names.end());
  }
  f.light_groups = groups;
  if (read_sidecar(path, h, f)) return f;  // the same record, copied instead of gathered from 67 channels
  f.has_breakdown = h.channels().findChannel(std::string(kEffectLayers[0]) + ".R") != nullptr;
  const size_t n = size_t(f.width) * size_t(f.height);
  f.pixels.resize(n);
  f.groups.resize(n * groups.size() * 3);
  // Each channel into a contiguous plane of its own (OpenEXR copies those quickly; a strided,
  // converting slice per channel into the 88-byte records is several times slower), then the
  // records are filled from the planes, rows in parallel.
  const std::vector<EffectChannel> channels = effect_channels(groups);
  std::vector<const EffectChannel*> used;
  for (const EffectChannel& c : channels) {
    if (c.name.starts_with("fx.") && !f.has_breakdown) continue;
    used.push_back(&c);
  }
  BigVector<uint32_t> planes(used.size() * n);  // float bits or uint ids
  std::vector<std::string> file_names;          // the channel each plane reads (older frames: id.object ...)
  Imf::FrameBuffer fb;
  for (size_t k = 0; k < used.size(); ++k) {
    const EffectChannel& c = *used[k];
    std::string name = c.name;
    const bool fx = name.starts_with("fx.");
    const Imf::Channel* ch = h.channels().findChannel(name);
    if (!ch && name == "IndexOB.X") ch = h.channels().findChannel(name = "id.object");
    if (!ch && name == "IndexMA.X") ch = h.channels().findChannel(name = "id.material");
    if (!ch)
      throw InputError(path, "channel " + c.name,
                       fx ? "missing (a frame rendered with --set film.effect_channels=true has it)" : "missing");
    if ((c.type == Imf::UINT) != (ch->type == Imf::UINT) || ch->xSampling != 1 || ch->ySampling != 1)
      throw InputError(path, "channel " + name, c.type == Imf::UINT ? "must be UINT" : "must be HALF or FLOAT");
    fb.insert(name, Imf::Slice::Make(c.type == Imf::UINT ? Imf::UINT : Imf::FLOAT, &planes[k * n], dw));
    file_names.push_back(name);
  }
  if (!read_raw_planes(file, file_names, planes, n)) {
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
  }
  const size_t G = groups.size();
  auto fill = [&](size_t i0, size_t i1) {
    for (size_t k = 0; k < used.size(); ++k) {
      const EffectChannel& c = *used[k];
      const uint32_t* src = &planes[k * n];
      for (size_t i = i0; i < i1; ++i) {
        char* dst = c.group ? reinterpret_cast<char*>(&f.groups[i * G * 3]) + c.offset
                            : reinterpret_cast<char*>(&f.pixels[i]) + c.offset;
        if (c.type == Imf::HALF) {
          const uint16_t hv = float_to_half(std::bit_cast<float>(src[i]));
          std::memcpy(dst, &hv, 2);
        } else {
          std::memcpy(dst, &src[i], 4);
        }
      }
    }
  };
  const size_t chunk = 1 << 16;
  std::vector<std::thread> threads;
  const size_t workers =
      std::max<size_t>(1, std::min<size_t>(std::thread::hardware_concurrency(), (n + chunk - 1) / chunk));
  for (size_t t = 0; t < workers; ++t)
    threads.emplace_back([&, t] {
      for (size_t i0 = t * chunk; i0 < n; i0 += workers * chunk) fill(i0, std::min(n, i0 + chunk));
    });
  for (std::thread& t : threads) t.join();
  return f;
}

}  // namespace

EffectFrame read_effect_frame(const std::string& path) {
  check_exr_bounds(path);  // a regular file (OpenEXR would block on a FIFO) whose header fits in it
  try {
    use_all_cores_for_exr();
    std::unique_ptr<Imf::MultiPartInputFile> file;
    int part = -1;
    {
      file = std::make_unique<Imf::MultiPartInputFile>(path.c_str());
      for (int p = 0; p < file->parts(); ++p)
        if (file->header(p).hasName() && file->header(p).name() == kEffectPartName) part = p;
    }
    if (part < 0) {
      file.reset();
      return effect_frame_from_single_part(path);
    }
    const Imf::Header& h = file->header(part);
    const std::string where = std::string("part ") + kEffectPartName;
    const Imath::Box2i dw = h.dataWindow();
    if (!(dw == file->header(0).dataWindow())) throw InputError(path, where, "data window differs from part 0's");
    const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, hh = int64_t(dw.max.y) - dw.min.y + 1;
    if (w <= 0 || hh <= 0 || w > (1 << 20) || hh > (1 << 20) ||
        double(w) * double(hh) * (sizeof(EffectPixel) + 6.0 * 16) > double(int64_t(1) << 36))
      throw InputError(path, where,
                       "data window of " + std::to_string(w) + "x" + std::to_string(hh) + " pixels is not a frame's");
    EffectFrame f;
    f.width = int(w);
    f.height = int(hh);
    f.has_breakdown = true;
    read_attributes(file->header(0), f.attributes);
    // Light groups in the film's order (the part's nytr/light_groups); their channels are checked below.
    const auto* groups = h.findTypedAttribute<Imf::StringAttribute>("nytr/light_groups");
    if (!groups) throw InputError(path, where, "has no nytr/light_groups attribute");
    try {
      nlohmann::json g = parse_json(groups->value(), path);
      f.light_groups = g.get<std::vector<std::string>>();
    } catch (const std::exception&) {  // InputError (syntax, depth) or nlohmann's type_error
      throw InputError(path, where + " attribute nytr/light_groups", "is not a JSON array of names");
    }
    const std::vector<EffectChannel> expected = effect_channels(f.light_groups);
    size_t count = 0;
    for (auto it = h.channels().begin(); it != h.channels().end(); ++it) ++count;
    for (const EffectChannel& c : expected) {
      const Imf::Channel* ch = h.channels().findChannel(c.name);
      if (!ch) throw InputError(path, where + " channel " + c.name, "missing");
      if (ch->type != c.type || ch->xSampling != 1 || ch->ySampling != 1)
        throw InputError(path, where + " channel " + c.name,
                         "has another pixel type or sampling than the part's specification");
    }
    if (count != expected.size())
      throw InputError(
          path, where,
          "has " + std::to_string(count) + " channels, its specification " + std::to_string(expected.size()));
    f.pixels.resize(size_t(w) * size_t(hh));
    f.groups.resize(f.pixels.size() * f.light_groups.size() * 3);
    Imf::InputPart in(*file, part);
    in.setFrameBuffer(effect_framebuffer(f, dw));
    in.readPixels(dw.min.y, dw.max.y);
    return f;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path, "", std::string("not a readable OpenEXR file: ") + e.what());
  }
}

void write_rgba_exr(const std::string& path, int width, int height, std::span<const float> rgba,
                    const std::vector<Film::Attribute>& attributes) {
  NYTR_CHECK(width > 0 && height > 0 && rgba.size() == size_t(width) * size_t(height) * 4);
  use_all_cores_for_exr();
  // Uncompressed: this file is re-written at every re-tune, and deflating its 33 MB (1920x1080)
  // took most of a re-run's write time on a loaded machine; Blender reads it as any other.
  Imf::Header header(width, height, 1.f, Imath::V2f(0, 0), 1.f, Imf::INCREASING_Y, Imf::NO_COMPRESSION);
  Imf::FrameBuffer fb;
  for (int k = 0; k < 4; ++k) {
    const std::string name(1, "RGBA"[k]);
    header.channels().insert(name, Imf::Channel(Imf::FLOAT));
    fb.insert(name, Imf::Slice(Imf::FLOAT, const_cast<char*>(reinterpret_cast<const char*>(rgba.data() + k)),
                               4 * sizeof(float), 4 * sizeof(float) * size_t(width)));
  }
  insert_attributes(header, attributes);
  write_exr_atomically(path, [&](FileOStream& stream) {
    Imf::OutputFile file(stream, header);
    file.setFrameBuffer(fb);
    file.writePixels(height);
  });
}

}  // namespace nytr::film
