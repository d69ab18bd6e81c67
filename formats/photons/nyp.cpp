#include "photons/nyp.h"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numeric>

#include "common/binary.h"
#include "common/record_file.h"
#include "core/error.h"
#include "core/file.h"
#include "core/parallel.h"
#include "core/tool.h"

static_assert(std::endian::native == std::endian::little, ".nyp is little-endian and is queried in place");

namespace nytr::photons {

namespace {

constexpr uint8_t kMagic[8] = {0x89, 'N', 'Y', 'P', '\r', '\n', 0x1a, '\n'};

struct Builder {
  std::vector<Photon>& in;
  std::vector<Photon> out;
  std::vector<uint32_t> idx;

  struct Subtree {
    size_t begin, end, node;
  };

  // Places idx[begin, end) as the subtree rooted at heap position `node`; with `rest`, the
  // subtrees `levels` below it are not built but listed there (for build_kdtree's parallel part).
  void build(size_t begin, size_t end, size_t node, int levels = -1, std::vector<Subtree>* rest = nullptr) {
    if (rest && levels == 0) {
      rest->push_back({begin, end, node});
      return;
    }
    const size_t n = end - begin;
    Bounds3 b;
    for (size_t i = begin; i < end; ++i) b.extend(in[idx[i]].position());
    Vec3 e = b.extent();
    int axis = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
    const size_t m = begin + left_subtree_size(n);
    auto less = [&](uint32_t a, uint32_t c) {
      float pa = in[a].p[axis], pc = in[c].p[axis];
      return pa < pc || (pa == pc && a < c);  // a total order: the tree does not depend on the algorithm
    };
    std::nth_element(idx.begin() + long(begin), idx.begin() + long(m), idx.begin() + long(end), less);
    Photon ph = in[idx[m]];
    const bool leaf = n == 1;
    ph.flags = (ph.flags & ~3u) | (leaf ? kLeaf : uint32_t(axis));
    out[node] = ph;
    if (m > begin) build(begin, m, 2 * node + 1, levels - 1, rest);
    if (end > m + 1) build(m + 1, end, 2 * node + 2, levels - 1, rest);
  }
};

void knn(const Photon* p, size_t n, size_t node, const Vec3& x, size_t k, float& max_d2, std::vector<Neighbour>& heap) {
  const Photon& ph = p[node];
  const size_t l = 2 * node + 1;
  auto cmp = [](const Neighbour& a, const Neighbour& b) { return a.dist2 < b.dist2; };
  if (l < n) {
    const int axis = ph.axis();
    const float d = x[axis] - ph.p[axis];
    const size_t near = d < 0.f ? l : l + 1, far = d < 0.f ? l + 1 : l;
    if (near < n) knn(p, n, near, x, k, max_d2, heap);
    if (far < n && d * d < max_d2) knn(p, n, far, x, k, max_d2, heap);
  }
  const Vec3 dv = ph.position() - x;
  const float d2 = glm::dot(dv, dv);
  if (d2 < max_d2) {
    if (heap.size() == k) {
      std::pop_heap(heap.begin(), heap.end(), cmp);
      heap.pop_back();
    }
    heap.push_back({uint32_t(node), d2});
    std::push_heap(heap.begin(), heap.end(), cmp);
    if (heap.size() == k) max_d2 = heap.front().dist2;
  }
}

void range(const Photon* p, size_t n, size_t node, const Vec3& x, float r2,
           const std::function<void(uint32_t, float)>& fn) {
  const Photon& ph = p[node];
  const size_t l = 2 * node + 1;
  const Vec3 dv = ph.position() - x;
  const float d2 = glm::dot(dv, dv);
  if (d2 <= r2) fn(uint32_t(node), d2);
  if (l < n) {
    const int axis = ph.axis();
    const float d = x[axis] - ph.p[axis];
    if (d <= 0.f || d * d <= r2) range(p, n, l, x, r2, fn);
    if (l + 1 < n && (d >= 0.f || d * d <= r2)) range(p, n, l + 1, x, r2, fn);
  }
}

uint64_t content_hash(const std::vector<Photon>& g, const std::vector<Photon>& c, const std::vector<Photon>& r) {
  uint64_t h = hash_bytes(g.data(), g.size() * sizeof(Photon));
  h = hash_bytes(c.data(), c.size() * sizeof(Photon), h);
  return hash_bytes(r.data(), r.size() * sizeof(Photon), h);
}

// Every photon a valid record, every node inside the box its ancestors' planes leave it (so the
// queries' pruning is exact), leaves and only leaves marked as such.
void check_tree(const formats::ByteValidator& v, const Photon* p, uint64_t n, uint64_t offset, const char* section) {
  struct Item {
    uint64_t node;
    Vec3 lo, hi;
  };
  std::vector<Item> stack;
  if (n) stack.push_back({0, Vec3(-kInfinity), Vec3(kInfinity)});
  while (!stack.empty()) {
    Item it = stack.back();
    stack.pop_back();
    const Photon& ph = p[it.node];
    const uint64_t at = offset + it.node * sizeof(Photon);
    const std::string who = "photon " + std::to_string(it.node);
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(ph.p[i])) v.fail(at + 4 * i, section, who + ": position is not finite");
      if (!std::isfinite(ph.power[i]) || ph.power[i] < 0.f)
        v.fail(at + 16 + 4 * i, section, who + ": power is negative or not finite");
      if (!std::isfinite(ph.wi[i])) v.fail(at + 28 + 4 * i, section, who + ": direction is not finite");
    }
    if (std::abs(glm::length(ph.direction()) - 1.f) > 1e-3f)
      v.fail(at + 28, section, who + ": direction is not a unit vector");
    if (ph.flags & ~0xff03u) v.fail(at + 12, section, who + ": unknown flag bits set");
    const uint64_t l = 2 * it.node + 1;
    const bool leaf = l >= n;
    if (leaf != (ph.axis() == int(kLeaf)))
      v.fail(at + 12, section, who + (leaf ? ": a leaf not marked as one" : ": an inner node marked as a leaf"));
    const Vec3 x = ph.position();
    for (int i = 0; i < 3; ++i)
      if (x[i] < it.lo[i] || x[i] > it.hi[i])
        v.fail(at, section, who + ": lies on the wrong side of an ancestor's split plane (not a kd-tree)");
    if (!leaf) {
      const int axis = ph.axis();
      Item left{l, it.lo, it.hi}, right{l + 1, it.lo, it.hi};
      left.hi[axis] = x[axis];
      right.lo[axis] = x[axis];
      stack.push_back(left);
      if (l + 1 < n) stack.push_back(right);
    }
  }
}

}  // namespace

size_t left_subtree_size(size_t n) {
  if (n <= 1) return 0;
  const int h = int(std::bit_width(n)) - 1;  // level of the last row (root at 0)
  const size_t full = (size_t(1) << h) - 1;  // nodes above the last row
  const size_t last = n - full;
  const size_t cap = size_t(1) << (h - 1);  // the left subtree's share of a full last row
  return (full - 1) / 2 + std::min(last, cap);
}

void build_kdtree(std::vector<Photon>& photons, int threads) {
  if (photons.empty()) return;
  Builder b{photons, std::vector<Photon>(photons.size()), std::vector<uint32_t>(photons.size())};
  std::iota(b.idx.begin(), b.idx.end(), 0u);
  if (threads == 1 || photons.size() < (size_t(1) << 16)) {
    b.build(0, photons.size(), 0);
  } else {
    // The top 5 levels here, then their 32 subtrees (disjoint index ranges and heap positions) in
    // parallel: the same tree as the serial build, node for node.
    std::vector<Builder::Subtree> rest;
    b.build(0, photons.size(), 0, 5, &rest);
    parallel_chunks(int(rest.size()), 1, threads, [&](int begin, int end) {
      for (int i = begin; i < end; ++i) b.build(rest[size_t(i)].begin, rest[size_t(i)].end, rest[size_t(i)].node);
    });
  }
  photons = std::move(b.out);
}

void PhotonTree::k_nearest(const Vec3& x, size_t k, float max_dist2, std::vector<Neighbour>& out) const {
  out.clear();
  if (n_ == 0 || k == 0) return;
  float d2 = max_dist2;
  knn(p_, n_, 0, x, k, d2, out);
  std::sort(out.begin(), out.end(), [](const Neighbour& a, const Neighbour& b) {
    return a.dist2 < b.dist2 || (a.dist2 == b.dist2 && a.index < b.index);
  });
}

void PhotonTree::within(const Vec3& x, float r2, const std::function<void(uint32_t, float)>& fn) const {
  if (n_) range(p_, n_, 0, x, r2, fn);
}

std::vector<uint8_t> encode_photon_map(const std::vector<Photon>& global, const std::vector<Photon>& caustic,
                                       const PhotonMapInfo& info, const std::vector<Photon>& irradiance) {
  nlohmann::json meta = {{"scene", info.scene},
                         {"scene_key", info.scene_key},
                         {"settings", info.settings},
                         {"emitted_global", info.emitted_global},
                         {"emitted_caustic", info.emitted_caustic},
                         {"tool_version", version_string()},
                         {"content_hash", hash_hex(content_hash(global, caustic, irradiance))}};
  if (!info.irradiance.is_null()) meta["irradiance"] = info.irradiance;
  std::vector<uint8_t> out = formats::encode_record_file(
      kMagic, kFormatVersion, sizeof(Photon),
      {{global.data(), global.size()}, {caustic.data(), caustic.size()}, {irradiance.data(), irradiance.size()}}, meta);
  try {
    (void)PhotonMapFile::from_memory(out.data(), out.size(), "<photon map being written>");
  } catch (const InputError& e) {
    throw RuntimeError(std::string("write_photon_map: invalid photon data: ") + e.what());
  }
  return out;
}

void write_photon_map(const std::string& path, const std::vector<Photon>& global, const std::vector<Photon>& caustic,
                      const PhotonMapInfo& info, const std::vector<Photon>& irradiance) {
  AtomicOutput output(path);
  std::vector<uint8_t> bytes = encode_photon_map(global, caustic, info, irradiance);
  {
    std::ofstream f(output.temp_path(), std::ios::binary | std::ios::trunc);
    if (!f) throw OutputError(path, std::string("cannot create temporary file: ") + std::strerror(errno));
    f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    f.close();
    if (!f) throw OutputError(path, "write failed (disk full?)");
  }
  output.commit();
}

PhotonMapFile::PhotonMapFile(PhotonMapFile&&) noexcept = default;
PhotonMapFile& PhotonMapFile::operator=(PhotonMapFile&&) noexcept = default;
PhotonMapFile::~PhotonMapFile() = default;

PhotonMapFile PhotonMapFile::open(const std::string& path) {
  PhotonMapFile f;
  f.file_ = std::make_unique<MappedFile>(MappedFile::map(path));
  f.path_ = path;
  f.validate();
  return f;
}

PhotonMapFile PhotonMapFile::from_memory(const void* data, size_t size, const std::string& name) {
  PhotonMapFile f;
  f.file_ = std::make_unique<MappedFile>(MappedFile::copy(data, size));
  f.path_ = name;
  f.validate();
  return f;
}

void PhotonMapFile::validate() {
  const uint8_t* b = file_->data();
  size_ = file_->size();
  formats::ByteValidator v{path_, b};
  formats::RecordFileLayout L =
      formats::validate_record_file(v, size_, kMagic, ".nyp", kFormatVersion, 3, sizeof(Photon));
  version_ = L.version;
  formats::check_record_metadata(v, L);
  const nlohmann::json& m = L.metadata;
  for (const char* key : {"emitted_global", "emitted_caustic"})
    if (!m.contains(key) || !m[key].is_number_unsigned())
      v.fail(L.metadata_offset, "metadata", std::string("/") + key + ": expected a non-negative integer");
  info_.scene = m["scene"].get<std::string>();
  info_.scene_key = m["scene_key"].get<std::string>();
  info_.settings = m["settings"];
  info_.tool_version = m["tool_version"].get<std::string>();
  info_.emitted_global = m["emitted_global"].get<uint64_t>();
  info_.emitted_caustic = m["emitted_caustic"].get<uint64_t>();
  // A path stores a photon at every diffuse hit: more photons than paths is normal, photons without a
  // path is not.
  if ((L.counts[0] > 0 && info_.emitted_global == 0) || (L.counts[1] > 0 && info_.emitted_caustic == 0))
    v.fail(L.metadata_offset, "metadata", "photons are stored but no paths were emitted for their map");
  // The irradiance records' settings: required with records, checked whenever present.
  if (m.contains("irradiance")) {
    const nlohmann::json& r = m["irradiance"];
    auto bad = [&](const std::string& what) { v.fail(L.metadata_offset, "metadata", "/irradiance" + what); };
    if (!r.is_object()) bad(": expected an object");
    for (const char* key : {"stride", "k"})
      if (!r.contains(key) || !r[key].is_number_unsigned() || r[key].get<uint64_t>() < 1 ||
          r[key].get<uint64_t>() > (uint64_t(1) << 20))
        bad(std::string("/") + key + ": expected an integer from 1 to 2^20");
    if (!r.contains("max_radius") || !r["max_radius"].is_number() || !(r["max_radius"].get<double>() > 0.0) ||
        !std::isfinite(r["max_radius"].get<double>()))
      bad("/max_radius: expected a positive number");
    if (!r.contains("density_filter") || !r["density_filter"].is_string() ||
        (r["density_filter"] != "cone" && r["density_filter"] != "box"))
      bad("/density_filter: expected \"cone\" or \"box\"");
    info_.irradiance = r;
  } else if (L.counts[2] > 0) {
    v.fail(L.metadata_offset, "metadata", "/irradiance: irradiance records without the settings they were made with");
  }
  if (L.counts[2] > L.counts[0])
    v.fail(L.offsets[2], "irradiance records", "more irradiance records than global photons (one per photon at most)");
  const char* names[3] = {"global photons", "caustic photons", "irradiance records"};
  const Photon* arrays[3];
  for (int i = 0; i < 3; ++i) {
    arrays[i] = reinterpret_cast<const Photon*>(b + L.offsets[i]);
    check_tree(v, arrays[i], L.counts[i], L.offsets[i], names[i]);
  }
  // A record's flags hold its split axis only (no bounce count).
  for (uint64_t i = 0; i < L.counts[2]; ++i)
    if (arrays[2][i].flags & ~3u)
      v.fail(L.offsets[2] + i * sizeof(Photon) + 12, names[2], "record " + std::to_string(i) + ": bounce bits set");
  uint64_t h = hash_bytes(arrays[0], L.counts[0] * sizeof(Photon));
  h = hash_bytes(arrays[1], L.counts[1] * sizeof(Photon), h);
  h = hash_bytes(arrays[2], L.counts[2] * sizeof(Photon), h);
  if (hash_hex(h) != m["content_hash"].get<std::string>())
    v.fail(L.offsets[0], "global photons",
           "the photons' content hash " + hash_hex(h) + " differs from the recorded " +
               m["content_hash"].get<std::string>() + " (corrupted file)");
  global_ = PhotonTree(arrays[0], L.counts[0]);
  caustic_ = PhotonTree(arrays[1], L.counts[1]);
  irradiance_ = PhotonTree(arrays[2], L.counts[2]);
}

void PhotonMapFile::require_scene(const std::string& scene_key) const {
  if (info_.scene_key != scene_key)
    throw InputError(path_, "metadata /scene_key",
                     "photon map made for another scene (key " + info_.scene_key + ", scene '" + info_.scene +
                         "'); this scene's key is " + scene_key + ": shoot the photons again with nytr-photons");
}

}  // namespace nytr::photons
