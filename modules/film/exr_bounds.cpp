// check_exr_bounds (film_internal.h): an OpenEXR file's headers read and bounded by hand before
// OpenEXR sees them. OpenEXR trusts the header: it sizes the chunk offset table from the data
// window (a mutated 600-byte file asked it for 1.5 GB and minutes of reading), allocates a preview
// image from its stated size, and line and tile buffers from the window and the channel list, all
// before it finds that the file holds nothing of the kind.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/file.h"
#include "film/film_internal.h"

namespace nytr::film {

namespace {

// OpenEXR's compression codes (ImfCompression.h) with the scanlines of one chunk and an upper
// bound of the decompressed bytes one stored byte can give. The bounds: RLE stores a run of up to
// 128 equal bytes in 2; deflate (ZIP, ZIPS, and PXR24's final stage, which also drops a quarter of
// each float) at most 1032 : 1; PIZ's Huffman codes a run of up to 255 equal values in a few bits;
// B44A stores a flat 4x4 block of halves in 3 bytes; DWA keeps one DC value per 8x8 block and
// deflates those, and run-length codes then deflates its other channels (64 x 1032). Each is
// rounded up generously: the bound refuses only files that cannot be.
struct Codec {
  const char* name;
  int lines;
  double ratio;
};
constexpr Codec kCodecs[] = {
    {"none", 1, 1.0},      {"RLE", 1, 128.0}, {"ZIPS", 1, 1100.0}, {"ZIP", 16, 1100.0},    {"PIZ", 32, 2100.0},
    {"PXR24", 16, 1500.0}, {"B44", 32, 2.5},  {"B44A", 32, 11.0},  {"DWAA", 32, 200000.0}, {"DWAB", 256, 200000.0},
};

struct Part {
  bool has_window = false, tiled = false, deep = false;
  int64_t x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  int compression = -1;
  uint32_t tile_x = 0, tile_y = 0;
  int64_t chunk_count = -1;  // multi-part files: the chunkCount attribute
  struct Channel {
    std::string name;
    int type = 0;  // 0 UINT, 1 HALF, 2 FLOAT
    int32_t xs = 1, ys = 1;
  };
  std::vector<Channel> channels;
};

// The value sizes of OpenEXR's fixed-size attribute types (ImfStandardAttributes, OpenEXR 3.1);
// 0 for a type of variable size or one OpenEXR does not know (it reads those by the stated size).
int fixed_size(const std::string& type) {
  static constexpr std::pair<const char*, int> kSizes[] = {
      {"box2i", 16},
      {"box2f", 16},
      {"chromaticities", 32},
      {"compression", 1},
      {"deepImageState", 1},
      {"double", 8},
      {"envmap", 1},
      {"float", 4},
      {"int", 4},
      {"keycode", 28},
      {"lineOrder", 1},
      {"m33d", 72},
      {"m33f", 36},
      {"m44d", 128},
      {"m44f", 64},
      {"rational", 8},
      {"tiledesc", 9},
      {"timecode", 8},
      {"v2d", 16},
      {"v2f", 8},
      {"v2i", 8},
      {"v3d", 24},
      {"v3f", 12},
      {"v3i", 12},
  };
  for (const auto& [name, size] : kSizes)
    if (type == name) return size;
  return 0;
}

class HeaderReader {
 public:
  HeaderReader(const std::string& path, const std::vector<unsigned char>& bytes, uint64_t file_size)
      : path_(path), b_(bytes), file_size_(file_size) {}

  [[noreturn]] void fail(size_t at, const std::string& what) const {
    throw InputError(path_, "byte " + std::to_string(at), what);
  }

  // A NUL-terminated name of at most `max` characters at pos_.
  std::string name(size_t max, const char* of) {
    const size_t start = pos_;
    for (size_t i = pos_; i < b_.size(); ++i)
      if (b_[i] == 0) {
        if (i - start > max)
          fail(start, std::string("header ") + of + " of " + std::to_string(i - start) + " characters (at most " +
                          std::to_string(max) + ")");
        pos_ = i + 1;
        return std::string(reinterpret_cast<const char*>(&b_[start]), i - start);
      }
    past_end(start);
  }

  // The headers run past the bytes read: past the file's end, past the cap, or only past the
  // prefix read so far (NeedMore: read() is run again on a longer one).
  struct NeedMore {};
  [[noreturn]] void past_end(size_t at) const {
    if (b_.size() < file_size_ && b_.size() < kMaxExrHeaderBytes) throw NeedMore{};
    if (b_.size() < file_size_)
      fail(at, "the headers are longer than " + std::to_string(kMaxExrHeaderBytes >> 20) + " MiB");
    fail(at, "truncated header");
  }

  uint32_t u32(size_t at) const {
    if (at + 4 > b_.size()) past_end(at);
    return uint32_t(b_[at]) | uint32_t(b_[at + 1]) << 8 | uint32_t(b_[at + 2]) << 16 | uint32_t(b_[at + 3]) << 24;
  }
  int32_t i32(size_t at) const { return int32_t(u32(at)); }

  std::vector<Part> read() {
    if (b_.size() < 8 || u32(0) != 20000630u) fail(0, "not a readable OpenEXR file: no magic number");
    const uint32_t version = u32(4);
    if ((version & 0xff) != 2) fail(4, "OpenEXR file version " + std::to_string(version & 0xff) + " (2 is read)");
    const bool single_tiled = version & 0x200, long_names = version & 0x400, deep = version & 0x800,
               multipart = version & 0x1000;
    const size_t max_name = long_names ? 255 : 31;
    pos_ = 8;
    std::vector<Part> parts;
    for (;;) {
      if (pos_ >= b_.size()) past_end(pos_);
      if (multipart && b_[pos_] == 0 && !parts.empty()) {  // the empty header ending the list
        ++pos_;
        break;
      }
      Part part;
      part.tiled = single_tiled && !multipart;
      part.deep = deep && !multipart;
      std::set<std::string> names;  // OpenEXR keeps the last of two values of one name
      for (;;) {                    // attributes up to the NUL ending the header
        if (pos_ >= b_.size()) past_end(pos_);
        if (b_[pos_] == 0) {
          ++pos_;
          break;
        }
        const size_t at = pos_;
        const std::string attr = name(max_name, "attribute name");
        const std::string type = name(max_name, "attribute type");
        if (!names.insert(attr).second) fail(at, "attribute '" + attr + "' is given twice");
        const int32_t size = i32(pos_);
        pos_ += 4;
        if (size < 0 || uint64_t(size) > file_size_ - pos_)
          fail(at, "attribute '" + attr + "' claims " + std::to_string(size) + " bytes, " +
                       std::to_string(file_size_ - pos_) + " remain in the file");
        if (pos_ + size_t(size) > b_.size()) past_end(at);
        value(part, at, attr, type, pos_, size_t(size));
        pos_ += size_t(size);
      }
      parts.push_back(std::move(part));
      if (!multipart) break;
    }
    return parts;
  }

  size_t end() const { return pos_; }

 private:
  void value(Part& part, size_t at, const std::string& attr, const std::string& type, size_t v, size_t size) {
    const std::string where = "attribute '" + attr + "'";
    // OpenEXR reads a value of a type it knows by the type, not by the stated size, and goes on
    // reading where the value ended: a size that differs from what the type consumes makes it read
    // the following bytes as the next attribute's name and size (a 24-byte "double" let a 5 KB
    // file ask for 1.6 GB). So the stated size must be exactly what OpenEXR will consume.
    if (const int fixed = fixed_size(type); fixed > 0 && size != size_t(fixed))
      fail(at, where + " of type " + type + " is " + std::to_string(size) + " bytes (" + std::to_string(fixed) +
                   " expected)");
    if (type == "floatvector" && size % 4 != 0)
      fail(at, where + " of type floatvector is " + std::to_string(size) + " bytes (not a multiple of 4)");
    if (type == "stringvector") {  // strings, each an int length and its characters, filling the value
      for (size_t p = v, stop = v + size; p < stop;) {
        if (stop - p < 4) fail(at, where + ": a string length runs past the attribute's end");
        const int32_t n = i32(p);
        if (n < 0 || size_t(n) > stop - p - 4)
          fail(at, where + ": a string of " + std::to_string(n) + " bytes runs past the attribute's end");
        p += 4 + size_t(n);
      }
    }
    if (type == "box2i" && attr == "dataWindow") {
      part.has_window = true;
      part.x0 = i32(v);
      part.y0 = i32(v + 4);
      part.x1 = i32(v + 8);
      part.y1 = i32(v + 12);
    } else if (type == "compression" && attr == "compression") {
      part.compression = b_[v];
    } else if (type == "tiledesc" && attr == "tiles") {
      part.tile_x = u32(v);
      part.tile_y = u32(v + 4);
    } else if (type == "string" && attr == "type") {
      const std::string t(reinterpret_cast<const char*>(&b_[v]), size);
      part.tiled = t == "tiledimage" || t == "deeptile";
      part.deep = t == "deepscanline" || t == "deeptile";
    } else if (type == "chlist") {
      // Every chlist, whatever its name: OpenEXR reads each one as a channel list, up to its empty
      // name (only "channels" describes the image).
      const size_t stop = v + size;
      size_t p = v;
      while (p < stop && b_[p] != 0) {
        size_t e = p;
        while (e < stop && b_[e] != 0) ++e;
        if (e + 17 > stop) fail(at, where + ": a channel entry runs past the attribute's end");
        Part::Channel c;
        c.name.assign(reinterpret_cast<const char*>(&b_[p]), e - p);
        c.type = i32(e + 1);
        c.xs = i32(e + 9);
        c.ys = i32(e + 13);
        if (c.type < 0 || c.type > 2)
          fail(at, where + ": channel '" + c.name + "' has pixel type " + std::to_string(c.type));
        if (c.xs < 1 || c.ys < 1)
          fail(at,
               where + ": channel '" + c.name + "' has sampling " + std::to_string(c.xs) + "x" + std::to_string(c.ys));
        if (attr == "channels") part.channels.push_back(std::move(c));
        p = e + 17;
      }
      // OpenEXR reads entries up to the empty name, whatever the stated size.
      if (p + 1 != stop)
        fail(at, where + ": the channel list ends " +
                     (p >= stop ? std::string("past the attribute's end") : "before the attribute's end"));
    } else if (type == "int" && attr == "chunkCount") {
      // A multi-part file's offset table has this many entries; OpenEXR allocates them first.
      part.chunk_count = i32(v);
      if (part.chunk_count < 0 || uint64_t(part.chunk_count) * 8 > file_size_ - v)
        fail(at, where + ": " + std::to_string(part.chunk_count) + " chunks, more than the file can hold");
    } else if (type == "preview") {
      // OpenEXR allocates width x height RGBA bytes for the preview before reading them.
      if (size < 8) fail(at, where + " of " + std::to_string(size) + " bytes");
      const double need = 8.0 + 4.0 * double(u32(v)) * double(u32(v + 4));
      if (need != double(size))
        fail(at, where + ": a preview of " + std::to_string(u32(v)) + "x" + std::to_string(u32(v + 4)) + " pixels in " +
                     std::to_string(size) + " bytes");
    }
  }

  const std::string& path_;
  const std::vector<unsigned char>& b_;
  uint64_t file_size_;
  size_t pos_ = 0;
};

}  // namespace

void check_exr_bounds(const std::string& path) {
  const uint64_t file_size = check_input_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot be read");
  // The headers are parsed from a prefix of the file, 64 KiB first (a frame's headers are a few
  // KB, Cryptomatte manifests may make them MBs), doubled until they fit, up to the cap.
  std::vector<unsigned char> bytes;
  std::vector<Part> parts;
  size_t end = 0;
  for (size_t want = size_t(1) << 16;; want *= 2) {
    const size_t n = size_t(std::min<uint64_t>({file_size, kMaxExrHeaderBytes, uint64_t(want)}));
    const size_t had = bytes.size();
    bytes.resize(n);
    if (!in.read(reinterpret_cast<char*>(bytes.data() + had), std::streamsize(n - had)))
      throw InputError(path, "", "cannot be read");
    HeaderReader r(path, bytes, file_size);
    try {
      parts = r.read();
      end = r.end();
      break;
    } catch (const HeaderReader::NeedMore&) {
    }
  }
  const double after_header = double(file_size - end);
  double table_bytes = 0, stored_bytes = 0;  // what the file must hold at the least
  for (size_t k = 0; k < parts.size(); ++k) {
    const Part& p = parts[k];
    const std::string part = parts.size() > 1 ? "part " + std::to_string(k) : std::string();
    if (p.deep) throw InputError(path, part, "deep images are not supported");
    if (!p.has_window) throw InputError(path, part, "the header has no dataWindow");
    if (p.compression < 0 || p.compression >= int(std::size(kCodecs)))
      throw InputError(
          path, part,
          p.compression < 0 ? "the header has no compression" : "unknown compression " + std::to_string(p.compression));
    const int64_t w = p.x1 - p.x0 + 1, h = p.y1 - p.y0 + 1;
    if (w <= 0 || h <= 0)
      throw InputError(path, part,
                       "empty data window (" + std::to_string(p.x0) + " " + std::to_string(p.y0) + " " +
                           std::to_string(p.x1) + " " + std::to_string(p.y1) + ")");
    const Codec& codec = kCodecs[p.compression];
    double raw = 0, pixel_bytes = 0;  // the level-0 image's bytes (a lower bound: sampled channels round down)
    for (const Part::Channel& c : p.channels) {
      const double bytes = c.type == 1 ? 2.0 : 4.0;
      raw += bytes * double(w / c.xs) * double(h / c.ys);
      pixel_bytes += bytes;
    }
    double chunks;
    if (p.tiled) {
      if (p.tile_x < 1 || p.tile_y < 1 || p.tile_x > (1u << 30) || p.tile_y > (1u << 30))
        throw InputError(path, part,
                         "tiles of " + std::to_string(p.tile_x) + "x" + std::to_string(p.tile_y) + " pixels");
      // OpenEXR allocates whole tiles whatever the image's size.
      if (double(p.tile_x) * double(p.tile_y) * pixel_bytes > double(kMaxExrTileBytes))
        throw InputError(path, part,
                         "tiles of " + std::to_string(p.tile_x) + "x" + std::to_string(p.tile_y) + " pixels of " +
                             std::to_string(int(pixel_bytes)) + " bytes are too large");
      chunks = double((w + p.tile_x - 1) / p.tile_x) * double((h + p.tile_y - 1) / p.tile_y);  // level 0 alone
    } else {
      chunks = double((h + codec.lines - 1) / codec.lines);
    }
    // An offset per chunk (8 bytes), and each chunk at least its y or tile coordinates and size.
    table_bytes += std::max(chunks, double(p.chunk_count)) * 16.0;
    stored_bytes += raw / codec.ratio;
    if (table_bytes > after_header)
      throw InputError(path, part,
                       "a data window of " + std::to_string(w) + "x" + std::to_string(h) + " pixels needs " +
                           std::to_string(int64_t(chunks)) + " chunks, more than the " +
                           std::to_string(int64_t(after_header)) + " bytes after the header can hold");
    if (table_bytes + stored_bytes > after_header)
      throw InputError(path, part,
                       "a data window of " + std::to_string(w) + "x" + std::to_string(h) + " pixels of " +
                           std::to_string(int(pixel_bytes)) + " bytes (" + codec.name +
                           " compression) needs more than the " + std::to_string(int64_t(after_header)) +
                           " bytes after the header");
  }
}

}  // namespace nytr::film
