// polatsk/blob.h — shared blobs: bulky task inputs (scene, geometry, textures) named by content hash.
//
// A tool puts the bytes once and passes the BlobId (8 bytes, fits an argument record) in each task's
// arguments. A task turns the bytes into the object it needs through materialise(), which builds that
// object once per process and caches it. In local mode the tool pre-seeds the object it already has
// with put_materialised(), so nothing is ever rebuilt; on a cluster node the bytes arrive once and
// the object is built on first use.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <typeindex>
#include <vector>

namespace polatsk {

// Content hash of a blob's bytes (nytr::hash_bytes, xxHash64), printed as 16 hex digits.
struct BlobId {
  uint64_t hash = 0;

  static BlobId of(const void* data, size_t size);  // hash only, stores nothing
  static BlobId from_hex(const std::string& hex);   // throws nytr::RuntimeError on a malformed name
  std::string hex() const;
  friend auto operator<=>(const BlobId&, const BlobId&) = default;
};

class BlobStore {
 public:
  using Bytes = std::vector<uint8_t>;
  using BytesPtr = std::shared_ptr<const Bytes>;

  BlobStore();
  ~BlobStore();
  BlobStore(const BlobStore&) = delete;
  BlobStore& operator=(const BlobStore&) = delete;

  // Stores the bytes under their content hash; putting the same content twice stores it once.
  BlobId put(Bytes bytes);
  BlobId put(const void* data, size_t size);
  BlobId put(BytesPtr bytes);

  // The bytes of a blob; throws nytr::RuntimeError naming the blob when it is unknown here (and the
  // fetcher, if any, cannot get it).
  BytesPtr get(BlobId id) const;
  bool contains(BlobId id) const;  // held locally (does not fetch)
  // Drops the bytes and every object materialised from them.
  void erase(BlobId id);
  size_t count() const;
  size_t total_bytes() const;
  std::vector<BlobId> ids() const;  // of the blobs held, in no order

  // A bound on the bytes of blobs held (0, the default, is none: a tool's store keeps what it put).
  // Past it the least recently used blobs (get, put, materialise) that nothing outside the store
  // holds — no task holds their bytes or an object built from them — are dropped with their objects,
  // each with a line at -v; a later get() fetches a dropped blob again through the fetcher. A blob in
  // use is never dropped: while blobs in use alone exceed the bound, the store holds more than it
  // (bytes held anywhere else count as in use: dropping them would free nothing).
  // Objects count nothing towards the bound (their size is unknown), only the bytes they came from.
  void set_capacity(size_t bytes);
  size_t capacity() const;
  // Drops unused blobs until the store fits its bound (put and get do it when they add a blob; call
  // it when a task ends, which may leave a blob unused). Cheap when the store fits. Returns the bytes
  // dropped.
  size_t trim();
  size_t evictions() const;  // blobs dropped by the bound so far

  // The object of type T built from blob `id`, built by `build(bytes)` at most once per store even
  // when many threads ask at the same time (the others wait for the first). A build that throws
  // caches nothing; the exception goes to the caller and a later call tries again. An object is
  // keyed by (blob, T), so one blob may be materialised as several types.
  template <class T>
  std::shared_ptr<const T> materialise(BlobId id, std::function<std::shared_ptr<const T>(const Bytes&)> build) {
    auto object = materialise_erased(
        id, typeid(T), [&build](const Bytes& bytes) -> std::shared_ptr<const void> { return build(bytes); });
    return std::static_pointer_cast<const T>(object);
  }
  // Seeds the cache with an object the process already holds (it replaces any earlier one). Put the
  // bytes as well: a cluster node, which has no such object, builds it from them.
  template <class T>
  void put_materialised(BlobId id, std::shared_ptr<const T> object) {
    put_materialised_erased(id, typeid(T), std::move(object));
  }
  bool has_materialised(BlobId id, std::type_index type) const;

  // For backends: where get() looks for a blob it does not hold (a cluster node asks the
  // coordinator). The fetched bytes are checked against the id and kept.
  using FetchFn = std::function<BytesPtr(BlobId)>;
  void set_fetcher(FetchFn fetch);

 private:
  using BuildFn = std::function<std::shared_ptr<const void>(const Bytes&)>;
  std::shared_ptr<const void> materialise_erased(BlobId id, std::type_index type, const BuildFn& build);
  void put_materialised_erased(BlobId id, std::type_index type, std::shared_ptr<const void> object);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace polatsk

template <>
struct std::hash<polatsk::BlobId> {
  size_t operator()(const polatsk::BlobId& id) const noexcept { return static_cast<size_t>(id.hash); }
};
