// A walk over a glTF 2.0 file (or GLB container) before assimp reads it. assimp 5.2 trusts the
// file: a GLB chunk length is allocated before it is checked, accessors are read wherever their
// offsets point, a byteStride smaller than the element reads overlapping garbage, NaN positions are
// dropped silently, node cycles recurse without end. Everything assimp would read is checked here
// against the glTF 2.0 specification, with the JSON path (or the GLB byte) of each error.
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.h"
#include "core/file.h"
#include "import.h"

namespace fs = std::filesystem;

namespace nytr::mesh {
namespace {

using Json = nlohmann::json;

constexpr int kMaxJsonDepth = 64;         // real files nest about 8 deep
constexpr int kMaxNodeDepth = 1000;       // node hierarchy (assimp recurses over it)
constexpr uint64_t kMaxCount = 1u << 30;  // elements per accessor

std::string decimal(double v) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

uint32_t le32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

int component_size(uint64_t type) {
  switch (type) {
    case 5120:  // BYTE
    case 5121:  // UNSIGNED_BYTE
      return 1;
    case 5122:  // SHORT
    case 5123:  // UNSIGNED_SHORT
      return 2;
    case 5125:  // UNSIGNED_INT
    case 5126:  // FLOAT
      return 4;
    default:
      return 0;
  }
}

int component_count(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4" || type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

// Base64 (RFC 4648, with padding optional); false on any other character.
bool decode_base64(std::string_view s, std::vector<uint8_t>& out) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+' || c == '-') return 62;
    if (c == '/' || c == '_') return 63;
    return -1;
  };
  while (!s.empty() && s.back() == '=') s.remove_suffix(1);
  out.clear();
  out.reserve(s.size() * 3 / 4);
  uint32_t acc = 0;
  int bits = 0;
  for (char c : s) {
    int v = value(c);
    if (v < 0) return false;
    acc = (acc << 6) | uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(uint8_t(acc >> bits));
    }
  }
  return bits < 6;  // a single leftover character is not base64
}

std::string percent_decode(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    auto hex = [](char c) { return std::isxdigit(static_cast<unsigned char>(c)) != 0; };
    if (s[i] == '%' && i + 2 < s.size() && hex(s[i + 1]) && hex(s[i + 2])) {
      out.push_back(char(std::stoi(s.substr(i + 1, 2), nullptr, 16)));
      i += 2;
    } else {
      out.push_back(s[i]);
    }
  }
  return out;
}

struct Accessor {
  uint64_t count = 0;
  uint64_t component_type = 0;
  int components = 0;
  bool normalized = false;
  const uint8_t* data = nullptr;  // first element
  uint64_t stride = 0;
  std::string type;
};

class GltfCheck {
 public:
  GltfCheck(const std::string& path, const MeshOptions& options, std::vector<std::string>& inputs)
      : path_(path), options_(options), inputs_(inputs) {}

  void run(const std::vector<uint8_t>& bytes, bool glb) {
    std::string_view json_text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    if (glb) json_text = split_glb(bytes);
    parse(json_text, glb ? 20 : 0);
    if (!j_.is_object()) fail("", "the document is not a JSON object");
    check_asset();
    check_extensions();
    check_buffers();
    check_buffer_views();
    check_accessors();
    check_images_textures_samplers();
    check_materials();
    check_meshes();
    check_nodes_and_scenes();
    check_skins();
    check_animations();
    check_cameras();
  }

 private:
  [[noreturn]] void fail(const std::string& ptr, const std::string& message) const {
    throw InputError(path_, "JSON " + (ptr.empty() ? std::string("/") : ptr), message);
  }

  // --- the GLB container (glTF 2.0 §4.4) ---
  std::string_view split_glb(const std::vector<uint8_t>& b) {
    auto at = [&](size_t offset, const std::string& m) -> InputError {
      return InputError(path_, "byte " + std::to_string(offset), m);
    };
    if (b.size() < 12) throw at(b.size(), "truncated GLB header (12 bytes needed)");
    if (std::memcmp(b.data(), "glTF", 4) != 0) throw at(0, "not a binary glTF file (no 'glTF' magic)");
    const uint32_t version = le32(&b[4]), length = le32(&b[8]);
    if (version != 2) throw at(4, "GLB version " + std::to_string(version) + " (nytr-mesh reads glTF 2.0)");
    if (length != b.size())
      throw at(8, "the header gives a length of " + std::to_string(length) + " bytes, the file has " +
                      std::to_string(b.size()));
    size_t pos = 12;
    std::string_view json;
    for (int chunk = 0; pos < b.size(); ++chunk) {
      if (b.size() - pos < 8) throw at(pos, "truncated chunk header");
      const uint32_t chunk_length = le32(&b[pos]), type = le32(&b[pos + 4]);
      if (chunk_length > b.size() - pos - 8)
        throw at(pos, "chunk " + std::to_string(chunk) + " claims " + std::to_string(chunk_length) + " bytes, " +
                          std::to_string(b.size() - pos - 8) + " remain in the file");
      const uint8_t* body = &b[pos + 8];
      if (chunk == 0) {
        if (type != 0x4E4F534Au) throw at(pos + 4, "the first chunk is not the JSON chunk");
        json = std::string_view(reinterpret_cast<const char*>(body), chunk_length);
      } else if (chunk == 1 && type == 0x004E4942u) {
        bin_ = body;
        bin_size_ = chunk_length;
      } else if (type == 0x4E4F534Au || type == 0x004E4942u) {
        throw at(pos + 4, "chunk " + std::to_string(chunk) + ": a second JSON or BIN chunk");
      }
      pos += 8 + size_t(chunk_length);
    }
    if (json.data() == nullptr) throw at(12, "no JSON chunk");
    return json;
  }

  void parse(std::string_view text, size_t base) {
    size_t i = text.size() >= 3 && std::memcmp(text.data(), "\xef\xbb\xbf", 3) == 0 ? 3 : 0;
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    if (i >= text.size() || text[i] != '{')
      throw InputError(path_, "byte " + std::to_string(base + i), "not a glTF file (expected a JSON object)");
    bool too_deep = false;
    try {
      j_ = Json::parse(text.begin() + std::ptrdiff_t(i), text.end(), [&](int depth, Json::parse_event_t event, Json&) {
        if (depth > kMaxJsonDepth && !too_deep) {
          too_deep = true;
          throw std::out_of_range("deep");
        }
        (void)event;
        return true;
      });
    } catch (const Json::parse_error& e) {
      std::string what = e.what();
      if (size_t p = what.find("parse error"); p != std::string::npos) what = what.substr(p);
      throw InputError(path_, "byte " + std::to_string(base + i + e.byte), "not valid JSON: " + what);
    } catch (const std::out_of_range&) {
      if (!too_deep) throw;
      throw InputError(path_, "", "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    } catch (const Json::out_of_range& e) {
      // A number beyond double's range (1e444): the library's own type, not std::out_of_range.
      std::string what = e.what();
      if (size_t p = what.find("] "); p != std::string::npos) what = what.substr(p + 2);
      throw InputError(path_, "", "not valid JSON: " + what);
    }
  }

  // --- typed access with JSON paths ---
  static std::string join(const std::string& ptr, const std::string& key) { return ptr + "/" + key; }
  static std::string join(const std::string& ptr, size_t i) { return ptr + "/" + std::to_string(i); }

  const Json* member(const Json& obj, const char* key) const {
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }
  // The array `key` of obj (empty when absent).
  const Json& array(const Json& obj, const char* key, const std::string& ptr) const {
    static const Json empty = Json::array();
    const Json* a = member(obj, key);
    if (!a) return empty;
    if (!a->is_array()) fail(join(ptr, key), "expected an array");
    return *a;
  }
  const Json& object_at(const Json& arr, size_t i, const std::string& ptr) const {
    if (!arr[i].is_object()) fail(join(ptr, i), "expected an object");
    return arr[i];
  }
  // A non-negative integer below `limit` (the size of what it indexes), or -1 when absent.
  int64_t index(const Json& obj, const char* key, const std::string& ptr, size_t limit, const char* of,
                bool required = false) const {
    const Json* v = member(obj, key);
    if (!v) {
      if (required) fail(join(ptr, key), "missing");
      return -1;
    }
    return index_value(*v, join(ptr, key), limit, of);
  }
  int64_t index_value(const Json& v, const std::string& ptr, size_t limit, const char* of) const {
    if (!v.is_number_integer() || v.get<int64_t>() < 0) fail(ptr, "expected an index (a non-negative integer)");
    const uint64_t i = v.get<uint64_t>();
    if (i >= limit)
      fail(ptr, "index " + std::to_string(i) + " is out of range (" + std::to_string(limit) + " " + of + ")");
    return int64_t(i);
  }
  uint64_t integer(const Json& obj, const char* key, const std::string& ptr, uint64_t fallback, uint64_t lo,
                   uint64_t hi) const {
    const Json* v = member(obj, key);
    if (!v) return fallback;
    if (!v->is_number_integer() || v->get<int64_t>() < 0 || v->get<uint64_t>() < lo || v->get<uint64_t>() > hi)
      fail(join(ptr, key), "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v->get<uint64_t>();
  }
  double number(const Json& v, const std::string& ptr, double lo, double hi) const {
    if (!v.is_number()) fail(ptr, "expected a number");
    const double d = v.get<double>();
    if (!std::isfinite(d) || d < lo || d > hi)
      fail(ptr, "value " + v.dump() + " is outside [" + decimal(lo) + ", " + decimal(hi) + "]");
    return d;
  }
  void numbers(const Json& obj, const char* key, const std::string& ptr, size_t n, double lo, double hi) const {
    const Json* v = member(obj, key);
    if (!v) return;
    if (!v->is_array() || v->size() != n)
      fail(join(ptr, key), "expected an array of " + std::to_string(n) + " numbers");
    for (size_t i = 0; i < n; ++i) number((*v)[i], join(join(ptr, key), i), lo, hi);
  }
  void name(const Json& obj, const std::string& ptr) const {
    const Json* v = member(obj, "name");
    if (!v) return;
    if (!v->is_string()) fail(join(ptr, "name"), "expected a string");
    if (std::string problem = name_problem(v->get_ref<const std::string&>()); !problem.empty())
      fail(join(ptr, "name"), problem);
  }
  size_t size_of(const char* key) const { return array(j_, key, "").size(); }

  // --- the document ---
  void check_asset() {
    const Json* asset = member(j_, "asset");
    if (!asset || !asset->is_object()) fail("/asset", "missing (every glTF file has an asset object)");
    const Json* version = member(*asset, "version");
    if (!version || !version->is_string()) fail("/asset/version", "missing");
    const std::string& v = version->get_ref<const std::string&>();
    if (v.rfind("2.", 0) != 0) fail("/asset/version", "glTF version '" + v + "' (nytr-mesh reads glTF 2.0)");
  }

  void check_extensions() {
    // What assimp 5.2 reads; a required extension it does not (Draco, meshopt, ...) would be misread.
    static const std::set<std::string> supported = {"KHR_materials_emissive_strength", "KHR_texture_transform",
                                                    "KHR_materials_pbrSpecularGlossiness", "KHR_materials_unlit",
                                                    "KHR_lights_punctual"};
    const Json& required = array(j_, "extensionsRequired", "");
    for (size_t i = 0; i < required.size(); ++i) {
      if (!required[i].is_string()) fail(join("/extensionsRequired", i), "expected a string");
      const std::string& e = required[i].get_ref<const std::string&>();
      if (!supported.count(e)) fail(join("/extensionsRequired", i), "required extension '" + e + "' is not supported");
    }
    if (const Json* ext = member(j_, "extensions"); ext && ext->is_object())
      if (const Json* lights = member(*ext, "KHR_lights_punctual"); lights && lights->is_object()) {
        const Json& list = array(*lights, "lights", "/extensions/KHR_lights_punctual");
        light_count_ = list.size();
        for (size_t i = 0; i < list.size(); ++i) {
          const std::string ptr = join("/extensions/KHR_lights_punctual/lights", i);
          const Json& l = object_at(list, i, "/extensions/KHR_lights_punctual/lights");
          numbers(l, "color", ptr, 3, 0, 1);
          if (const Json* in = member(l, "intensity")) number(*in, join(ptr, "intensity"), 0, 3.4e38);
          if (const Json* r = member(l, "range")) number(*r, join(ptr, "range"), 0, 3.4e38);
          name(l, ptr);
        }
      }
  }

  // A URI's file, resolved in the model's folder (or refused), or the bytes of a data: URI.
  std::vector<uint8_t> load_uri(const std::string& uri, const std::string& ptr, const char* what) {
    std::vector<uint8_t> out;
    if (uri.rfind("data:", 0) == 0) {
      const size_t comma = uri.find(',');
      if (comma == std::string::npos || comma < 7 || uri.compare(comma - 7, 7, ";base64") != 0)
        fail(ptr, "a data: URI must be base64 (data:<type>;base64,...)");
      if (!decode_base64(std::string_view(uri).substr(comma + 1), out)) fail(ptr, "invalid base64 in the data: URI");
      return out;
    }
    if (uri.find("://") != std::string::npos) fail(ptr, std::string(what) + " URI '" + uri + "' is not a local file");
    const std::string decoded = percent_decode(uri);
    if (std::string problem = name_problem(decoded); !problem.empty())
      fail(ptr, std::string(what) + " file name: " + problem);
    const std::string file =
        resolve_reference(path_, decoded, options_.allow_outside_files, path_, "JSON " + ptr, what);
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) fail(ptr, std::string(what) + " '" + file + "' not found");
    inputs_.push_back(file);
    return read_file_bytes(file);
  }

  void check_buffers() {
    const Json& buffers = array(j_, "buffers", "");
    for (size_t i = 0; i < buffers.size(); ++i) {
      const std::string ptr = join("/buffers", i);
      const Json& b = object_at(buffers, i, "/buffers");
      const uint64_t length = integer(b, "byteLength", ptr, 0, 1, std::numeric_limits<uint32_t>::max());
      if (!member(b, "byteLength")) fail(join(ptr, "byteLength"), "missing");
      name(b, ptr);
      const Json* uri = member(b, "uri");
      Buffer buf;
      if (uri) {
        if (!uri->is_string()) fail(join(ptr, "uri"), "expected a string");
        buf.owned = load_uri(uri->get<std::string>(), join(ptr, "uri"), "buffer");
        buf.data = buf.owned.data();
        buf.size = buf.owned.size();
      } else {
        if (i != 0 || !bin_) fail(ptr, "a buffer without a uri must be the GLB's BIN chunk (buffer 0 of a .glb)");
        buf.data = bin_;
        buf.size = bin_size_;
      }
      if (buf.size < length)
        fail(join(ptr, "byteLength"),
             "byteLength " + std::to_string(length) + " but the data has " + std::to_string(buf.size) + " bytes");
      buf.size = length;
      buffers_.push_back(std::move(buf));
      buffers_.back().data = buffers_.back().owned.empty() ? buffers_.back().data : buffers_.back().owned.data();
    }
  }

  void check_buffer_views() {
    const Json& views = array(j_, "bufferViews", "");
    for (size_t i = 0; i < views.size(); ++i) {
      const std::string ptr = join("/bufferViews", i);
      const Json& v = object_at(views, i, "/bufferViews");
      const int64_t buffer = index(v, "buffer", ptr, buffers_.size(), "buffers", true);
      const uint64_t offset = integer(v, "byteOffset", ptr, 0, 0, std::numeric_limits<uint32_t>::max());
      if (!member(v, "byteLength")) fail(join(ptr, "byteLength"), "missing");
      const uint64_t length = integer(v, "byteLength", ptr, 0, 1, std::numeric_limits<uint32_t>::max());
      const uint64_t stride = integer(v, "byteStride", ptr, 0, 4, 252);
      if (stride % 4) fail(join(ptr, "byteStride"), "must be a multiple of 4");
      const Buffer& b = buffers_[size_t(buffer)];
      if (offset + length > b.size)
        fail(ptr, "bytes " + std::to_string(offset) + ".." + std::to_string(offset + length) + " lie outside buffer " +
                      std::to_string(buffer) + " (" + std::to_string(b.size) + " bytes)");
      name(v, ptr);
      views_.push_back({b.data + offset, length, stride});
    }
  }

  void check_accessors() {
    const Json& accessors = array(j_, "accessors", "");
    for (size_t i = 0; i < accessors.size(); ++i) {
      const std::string ptr = join("/accessors", i);
      const Json& a = object_at(accessors, i, "/accessors");
      Accessor acc;
      if (member(a, "sparse")) fail(join(ptr, "sparse"), "sparse accessors are not supported");
      const Json* type = member(a, "type");
      if (!type || !type->is_string() || !component_count(type->get<std::string>()))
        fail(join(ptr, "type"), "expected SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3 or MAT4");
      acc.type = type->get<std::string>();
      acc.components = component_count(acc.type);
      if (!member(a, "componentType")) fail(join(ptr, "componentType"), "missing");
      acc.component_type = integer(a, "componentType", ptr, 0, 5120, 5126);
      const int csize = component_size(acc.component_type);
      if (!csize) fail(join(ptr, "componentType"), "unknown component type " + std::to_string(acc.component_type));
      if (!member(a, "count")) fail(join(ptr, "count"), "missing");
      acc.count = integer(a, "count", ptr, 0, 1, kMaxCount);
      if (const Json* n = member(a, "normalized")) {
        if (!n->is_boolean()) fail(join(ptr, "normalized"), "expected true or false");
        acc.normalized = n->get<bool>();
      }
      const int64_t view = index(a, "bufferView", ptr, views_.size(), "buffer views");
      if (view < 0) fail(ptr, "an accessor without a bufferView (all zeros) is not supported");
      const View& v = views_[size_t(view)];
      const uint64_t offset = integer(a, "byteOffset", ptr, 0, 0, std::numeric_limits<uint32_t>::max());
      const uint64_t element = uint64_t(csize) * uint64_t(acc.components);
      acc.stride = v.stride ? v.stride : element;
      if (acc.stride < element)
        fail(join(join("/bufferViews", size_t(view)), "byteStride"),
             "byteStride " + std::to_string(acc.stride) + " is smaller than the " + std::to_string(element) +
                 "-byte elements of accessor " + std::to_string(i));
      if (offset % uint64_t(csize) || acc.stride % uint64_t(csize))
        fail(join(ptr, "byteOffset"), "not aligned to the " + std::to_string(csize) + "-byte components");
      const uint64_t end = offset + acc.stride * (acc.count - 1) + element;
      if (end > v.length)
        fail(ptr, std::to_string(acc.count) + " elements need " + std::to_string(end) + " bytes, buffer view " +
                      std::to_string(view) + " has " + std::to_string(v.length));
      for (const char* bound : {"min", "max"})
        if (const Json* m = member(a, bound)) {
          if (!m->is_array() || m->size() != size_t(acc.components))
            fail(join(ptr, bound), "expected " + std::to_string(acc.components) + " numbers");
          for (size_t k = 0; k < m->size(); ++k) number((*m)[k], join(join(ptr, bound), k), -3.4e38, 3.4e38);
        }
      name(a, ptr);
      acc.data = v.data + offset;
      accessors_.push_back(acc);
    }
  }

  double component(const Accessor& a, uint64_t element, int c) const {
    const uint8_t* p = a.data + element * a.stride + uint64_t(c) * uint64_t(component_size(a.component_type));
    switch (a.component_type) {
      case 5120:
        return double(int8_t(p[0]));
      case 5121:
        return double(p[0]);
      case 5122: {
        int16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      case 5123: {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      case 5125: {
        uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
      }
      default: {
        float v;
        std::memcpy(&v, p, 4);
        return v;
      }
    }
  }

  const Accessor& accessor(const Json& obj, const char* key, const std::string& ptr, bool required = false) {
    const int64_t i = index(obj, key, ptr, accessors_.size(), "accessors", required);
    static const Accessor none;
    return i < 0 ? none : accessors_[size_t(i)];
  }

  void texture_ref(const Json& obj, const char* key, const std::string& ptr) {
    const Json* t = member(obj, key);
    if (!t) return;
    if (!t->is_object()) fail(join(ptr, key), "expected a texture reference object");
    index(*t, "index", join(ptr, key), size_of("textures"), "textures", true);
    integer(*t, "texCoord", join(ptr, key), 0, 0, 7);
    if (const Json* s = member(*t, "scale")) number(*s, join(join(ptr, key), "scale"), -1e6, 1e6);
    if (const Json* s = member(*t, "strength")) number(*s, join(join(ptr, key), "strength"), 0, 1);
  }

  void check_images_textures_samplers() {
    const Json& images = array(j_, "images", "");
    for (size_t i = 0; i < images.size(); ++i) {
      const std::string ptr = join("/images", i);
      const Json& im = object_at(images, i, "/images");
      name(im, ptr);
      if (const Json* uri = member(im, "uri")) {
        if (!uri->is_string()) fail(join(ptr, "uri"), "expected a string");
        const std::string u = uri->get<std::string>();
        if (u.rfind("data:", 0) == 0) {
          std::vector<uint8_t> bytes = load_uri(u, join(ptr, "uri"), "image");
          (void)bytes;
        } else {
          if (u.find("://") != std::string::npos) fail(join(ptr, "uri"), "image URI '" + u + "' is not a local file");
          const std::string decoded = percent_decode(u);
          if (std::string problem = name_problem(decoded); !problem.empty())
            fail(join(ptr, "uri"), "image file name: " + problem);
          const std::string file = resolve_reference(path_, decoded, options_.allow_outside_files, path_,
                                                     "JSON " + join(ptr, "uri"), "image");
          std::error_code ec;
          if (!fs::is_regular_file(file, ec)) fail(join(ptr, "uri"), "image '" + file + "' not found");
          inputs_.push_back(file);
        }
      } else {
        index(im, "bufferView", ptr, views_.size(), "buffer views", true);
        const Json* mime = member(im, "mimeType");
        if (!mime || !mime->is_string()) fail(join(ptr, "mimeType"), "an image in a buffer view needs a mimeType");
      }
    }
    const Json& samplers = array(j_, "samplers", "");
    for (size_t i = 0; i < samplers.size(); ++i) object_at(samplers, i, "/samplers");
    const Json& textures = array(j_, "textures", "");
    for (size_t i = 0; i < textures.size(); ++i) {
      const std::string ptr = join("/textures", i);
      const Json& t = object_at(textures, i, "/textures");
      index(t, "source", ptr, images.size(), "images");
      index(t, "sampler", ptr, samplers.size(), "samplers");
      name(t, ptr);
    }
  }

  void check_materials() {
    const Json& materials = array(j_, "materials", "");
    for (size_t i = 0; i < materials.size(); ++i) {
      const std::string ptr = join("/materials", i);
      const Json& m = object_at(materials, i, "/materials");
      name(m, ptr);
      if (const Json* pbr = member(m, "pbrMetallicRoughness")) {
        const std::string p = join(ptr, "pbrMetallicRoughness");
        if (!pbr->is_object()) fail(p, "expected an object");
        numbers(*pbr, "baseColorFactor", p, 4, 0, 1);
        for (const char* f : {"metallicFactor", "roughnessFactor"})
          if (const Json* v = member(*pbr, f)) number(*v, join(p, f), 0, 1);
        texture_ref(*pbr, "baseColorTexture", p);
        texture_ref(*pbr, "metallicRoughnessTexture", p);
      }
      numbers(m, "emissiveFactor", ptr, 3, 0, 1);
      texture_ref(m, "normalTexture", ptr);
      texture_ref(m, "occlusionTexture", ptr);
      texture_ref(m, "emissiveTexture", ptr);
      if (const Json* c = member(m, "alphaCutoff")) number(*c, join(ptr, "alphaCutoff"), 0, 1);
      if (const Json* ext = member(m, "extensions"); ext && ext->is_object())
        if (const Json* es = member(*ext, "KHR_materials_emissive_strength"); es && es->is_object())
          if (const Json* s = member(*es, "emissiveStrength"))
            number(*s, join(ptr, "extensions/KHR_materials_emissive_strength/emissiveStrength"), 0, 1e9);
    }
  }

  void check_meshes() {
    const Json& meshes = array(j_, "meshes", "");
    const size_t materials = size_of("materials");
    for (size_t i = 0; i < meshes.size(); ++i) {
      const std::string ptr = join("/meshes", i);
      const Json& mesh = object_at(meshes, i, "/meshes");
      name(mesh, ptr);
      const Json& prims = array(mesh, "primitives", ptr);
      if (prims.empty()) fail(join(ptr, "primitives"), "a mesh needs at least one primitive");
      for (size_t k = 0; k < prims.size(); ++k) {
        const std::string pp = join(join(ptr, "primitives"), k);
        const Json& prim = object_at(prims, k, join(ptr, "primitives"));
        const Json* attrs = member(prim, "attributes");
        if (!attrs || !attrs->is_object()) fail(join(pp, "attributes"), "missing");
        const std::string ap = join(pp, "attributes");
        const Accessor& pos = accessor(*attrs, "POSITION", ap, true);
        if (pos.type != "VEC3" || pos.component_type != 5126)
          fail(join(ap, "POSITION"), "positions must be VEC3 of FLOAT (5126)");
        for (auto it = attrs->begin(); it != attrs->end(); ++it) {
          const Accessor& a = accessor(*attrs, it.key().c_str(), ap);
          if (a.count != pos.count)
            fail(join(ap, it.key()),
                 "has " + std::to_string(a.count) + " elements, POSITION has " + std::to_string(pos.count));
        }
        finite(pos, join(ap, "POSITION"), "position");
        if (member(*attrs, "NORMAL")) {
          const Accessor& n = accessor(*attrs, "NORMAL", ap);
          if (n.type != "VEC3" || n.component_type != 5126)
            fail(join(ap, "NORMAL"), "normals must be VEC3 of FLOAT (5126)");
          finite(n, join(ap, "NORMAL"), "normal");
        }
        for (int t = 0; t < 8; ++t) {
          const std::string key = "TEXCOORD_" + std::to_string(t);
          if (!member(*attrs, key.c_str())) continue;
          const Accessor& uv = accessor(*attrs, key.c_str(), ap);
          if (uv.type != "VEC2" || !(uv.component_type == 5126 ||
                                     (uv.normalized && (uv.component_type == 5121 || uv.component_type == 5123))))
            fail(join(ap, key), "texture coordinates must be VEC2 of FLOAT or normalized UNSIGNED_BYTE/SHORT");
          if (uv.component_type == 5126) finite(uv, join(ap, key), "texture coordinate");
        }
        const uint64_t mode = integer(prim, "mode", pp, 4, 0, 6);
        uint64_t corners = pos.count;
        if (member(prim, "indices")) {
          const Accessor& idx = accessor(prim, "indices", pp);
          if (idx.type != "SCALAR" ||
              !(idx.component_type == 5121 || idx.component_type == 5123 || idx.component_type == 5125))
            fail(join(pp, "indices"), "indices must be SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
          for (uint64_t e = 0; e < idx.count; ++e)
            if (const double v = component(idx, e, 0); v >= double(pos.count))
              fail(join(pp, "indices"), "index " + std::to_string(e) + " is " + std::to_string(uint64_t(v)) +
                                            ", out of range (" + std::to_string(pos.count) + " vertices)");
          corners = idx.count;
        }
        if (mode == 4 && corners % 3)
          fail(pp, std::to_string(corners) + " corners do not make whole triangles (mode 4: a multiple of 3)");
        if (mode >= 4 && corners < 3) fail(pp, "fewer than 3 corners for triangles");
        index(prim, "material", pp, materials, "materials");
        const Json& targets = array(prim, "targets", pp);
        for (size_t t = 0; t < targets.size(); ++t) {
          const Json& target = object_at(targets, t, join(pp, "targets"));
          for (auto it = target.begin(); it != target.end(); ++it) {
            const Accessor& a = accessor(target, it.key().c_str(), join(join(pp, "targets"), t));
            if (a.count != pos.count)
              fail(join(join(join(pp, "targets"), t), it.key()), "morph target size differs from POSITION's");
            if (a.component_type == 5126) finite(a, join(join(join(pp, "targets"), t), it.key()), "morph target value");
          }
        }
      }
    }
  }

  void finite(const Accessor& a, const std::string& ptr, const char* what) const {
    for (uint64_t e = 0; e < a.count; ++e)
      for (int c = 0; c < a.components; ++c) {
        const double v = component(a, e, c);
        if (!std::isfinite(v))
          fail(ptr, std::string(std::isnan(v) ? "NaN" : "infinite") + " " + what + " in element " + std::to_string(e));
      }
  }

  void check_nodes_and_scenes() {
    const Json& nodes = array(j_, "nodes", "");
    const size_t n = nodes.size();
    std::vector<int64_t> parent(n, -1);
    for (size_t i = 0; i < n; ++i) {
      const std::string ptr = join("/nodes", i);
      const Json& node = object_at(nodes, i, "/nodes");
      name(node, ptr);
      index(node, "mesh", ptr, size_of("meshes"), "meshes");
      index(node, "skin", ptr, size_of("skins"), "skins");
      index(node, "camera", ptr, size_of("cameras"), "cameras");
      numbers(node, "matrix", ptr, 16, -3.4e38, 3.4e38);
      numbers(node, "translation", ptr, 3, -3.4e38, 3.4e38);
      numbers(node, "rotation", ptr, 4, -1, 1);
      numbers(node, "scale", ptr, 3, -3.4e38, 3.4e38);
      if (const Json* w = member(node, "weights"); w && !w->is_array()) fail(join(ptr, "weights"), "expected an array");
      if (const Json* ext = member(node, "extensions"); ext && ext->is_object())
        if (const Json* l = member(*ext, "KHR_lights_punctual"); l && l->is_object())
          index(*l, "light", join(ptr, "extensions/KHR_lights_punctual"), light_count_, "lights", true);
      const Json& children = array(node, "children", ptr);
      for (size_t c = 0; c < children.size(); ++c) {
        const std::string cp = join(join(ptr, "children"), c);
        const size_t child = size_t(index_value(children[c], cp, n, "nodes"));
        if (child == i) fail(cp, "a node cannot be its own child");
        if (parent[child] >= 0)
          fail(cp, "node " + std::to_string(child) + " is already a child of node " + std::to_string(parent[child]));
        parent[child] = int64_t(i);
      }
    }
    // With one parent each, a cycle is a walk up that never ends; the hierarchy's depth is bounded.
    for (size_t i = 0; i < n; ++i) {
      int depth = 0;
      for (int64_t p = parent[i]; p >= 0; p = parent[size_t(p)])
        if (++depth > kMaxNodeDepth || size_t(depth) > n)
          fail(join("/nodes", i), size_t(depth) > n ? "the node hierarchy has a cycle"
                                                    : "nodes nested deeper than " + std::to_string(kMaxNodeDepth));
    }
    const Json& scenes = array(j_, "scenes", "");
    index(j_, "scene", "", scenes.size(), "scenes");
    for (size_t s = 0; s < scenes.size(); ++s) {
      const std::string ptr = join("/scenes", s);
      const Json& scene = object_at(scenes, s, "/scenes");
      name(scene, ptr);
      const Json& roots = array(scene, "nodes", ptr);
      for (size_t r = 0; r < roots.size(); ++r) {
        const size_t node = size_t(index_value(roots[r], join(join(ptr, "nodes"), r), n, "nodes"));
        if (parent[node] >= 0)
          fail(join(join(ptr, "nodes"), r), "node " + std::to_string(node) + " is not a root (its parent is node " +
                                                std::to_string(parent[node]) + ")");
      }
    }
  }

  void check_skins() {
    const Json& skins = array(j_, "skins", "");
    const size_t n = size_of("nodes");
    for (size_t i = 0; i < skins.size(); ++i) {
      const std::string ptr = join("/skins", i);
      const Json& skin = object_at(skins, i, "/skins");
      name(skin, ptr);
      const Json& joints = array(skin, "joints", ptr);
      if (joints.empty()) fail(join(ptr, "joints"), "a skin needs at least one joint");
      for (size_t k = 0; k < joints.size(); ++k) index_value(joints[k], join(join(ptr, "joints"), k), n, "nodes");
      index(skin, "skeleton", ptr, n, "nodes");
      if (member(skin, "inverseBindMatrices")) {
        const Accessor& m = accessor(skin, "inverseBindMatrices", ptr);
        if (m.type != "MAT4" || m.component_type != 5126 || m.count < joints.size())
          fail(join(ptr, "inverseBindMatrices"), "expected MAT4 of FLOAT with one matrix per joint");
      }
    }
  }

  void check_animations() {
    const Json& animations = array(j_, "animations", "");
    const size_t n = size_of("nodes");
    for (size_t i = 0; i < animations.size(); ++i) {
      const std::string ptr = join("/animations", i);
      const Json& anim = object_at(animations, i, "/animations");
      name(anim, ptr);
      const Json& samplers = array(anim, "samplers", ptr);
      std::vector<std::pair<const Accessor*, const Accessor*>> io;
      std::vector<bool> cubic;
      for (size_t s = 0; s < samplers.size(); ++s) {
        const std::string sp = join(join(ptr, "samplers"), s);
        const Json& sampler = object_at(samplers, s, join(ptr, "samplers"));
        const Accessor& in = accessor(sampler, "input", sp, true);
        const Accessor& out = accessor(sampler, "output", sp, true);
        if (in.type != "SCALAR" || in.component_type != 5126)
          fail(join(sp, "input"), "key times must be SCALAR of FLOAT");
        finite(in, join(sp, "input"), "key time");
        std::string interpolation = "LINEAR";
        if (const Json* ip = member(sampler, "interpolation")) {
          if (!ip->is_string()) fail(join(sp, "interpolation"), "expected LINEAR, STEP or CUBICSPLINE");
          interpolation = ip->get<std::string>();
          if (interpolation != "LINEAR" && interpolation != "STEP" && interpolation != "CUBICSPLINE")
            fail(join(sp, "interpolation"), "expected LINEAR, STEP or CUBICSPLINE");
        }
        io.push_back({&in, &out});
        cubic.push_back(interpolation == "CUBICSPLINE");
      }
      const Json& channels = array(anim, "channels", ptr);
      for (size_t c = 0; c < channels.size(); ++c) {
        const std::string cp = join(join(ptr, "channels"), c);
        const Json& channel = object_at(channels, c, join(ptr, "channels"));
        const size_t s = size_t(index(channel, "sampler", cp, samplers.size(), "samplers", true));
        const Json* target = member(channel, "target");
        if (!target || !target->is_object()) fail(join(cp, "target"), "missing");
        index(*target, "node", join(cp, "target"), n, "nodes");
        const Json* p = member(*target, "path");
        if (!p || !p->is_string()) fail(join(join(cp, "target"), "path"), "missing");
        const std::string path = p->get<std::string>();
        const char* type = path == "translation" || path == "scale" ? "VEC3" : path == "rotation" ? "VEC4" : nullptr;
        if (!type && path != "weights")
          fail(join(join(cp, "target"), "path"), "expected translation, rotation, scale or weights");
        const Accessor& in = *io[s].first;
        const Accessor& out = *io[s].second;
        const uint64_t needed = in.count * (cubic[s] ? 3 : 1);
        if (type && (out.type != type || out.count < needed))
          fail(join(join(ptr, "samplers"), s),
               std::string("output must be ") + type + " with " + std::to_string(needed) + " elements for " + path);
        if (type && out.component_type == 5126)
          finite(out, join(join(join(ptr, "samplers"), s), "output"), "key value");
        if (!type && out.count < needed) fail(join(join(ptr, "samplers"), s), "output has fewer elements than input");
      }
    }
  }

  void check_cameras() {
    const Json& cameras = array(j_, "cameras", "");
    for (size_t i = 0; i < cameras.size(); ++i) {
      const std::string ptr = join("/cameras", i);
      const Json& cam = object_at(cameras, i, "/cameras");
      name(cam, ptr);
      for (const char* kind : {"perspective", "orthographic"})
        if (const Json* p = member(cam, kind)) {
          if (!p->is_object()) fail(join(ptr, kind), "expected an object");
          for (auto it = p->begin(); it != p->end(); ++it)
            if (it.key() != "extensions" && it.key() != "extras")
              number(*it, join(join(ptr, kind), it.key()), -3.4e38, 3.4e38);
        }
    }
  }

  struct Buffer {
    std::vector<uint8_t> owned;
    const uint8_t* data = nullptr;
    uint64_t size = 0;
  };
  struct View {
    const uint8_t* data;
    uint64_t length, stride;
  };

  const std::string& path_;
  const MeshOptions& options_;
  std::vector<std::string>& inputs_;
  Json j_;
  const uint8_t* bin_ = nullptr;
  uint64_t bin_size_ = 0;
  size_t light_count_ = 0;
  std::vector<Buffer> buffers_;
  std::vector<View> views_;
  std::vector<Accessor> accessors_;
};

}  // namespace

void check_gltf(const std::string& path, const std::vector<uint8_t>& bytes, bool glb, const MeshOptions& options,
                std::vector<std::string>& inputs) {
  GltfCheck(path, options, inputs).run(bytes, glb);
}

}  // namespace nytr::mesh
