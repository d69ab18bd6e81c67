#include "polatsk/blob.h"

#include <tbb/task_arena.h>

#include <map>
#include <mutex>
#include <unordered_map>

#include "core/error.h"
#include "core/file.h"

namespace polatsk {

BlobId BlobId::of(const void* data, size_t size) { return BlobId{nytr::hash_bytes(data, size)}; }

BlobId BlobId::from_hex(const std::string& hex) {
  if (hex.size() != 16 || hex.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
    throw nytr::RuntimeError("polatsk: '" + hex + "' is not a blob name (16 hex digits)");
  return BlobId{std::stoull(hex, nullptr, 16)};
}

std::string BlobId::hex() const { return nytr::hash_hex(hash); }

namespace {

// One materialised object. Its own mutex makes a second thread wait while the first builds, without
// holding the store's lock during a (possibly long) build.
struct Slot {
  std::mutex mutex;
  std::shared_ptr<const void> object;
};

}  // namespace

struct BlobStore::Impl {
  mutable std::mutex mutex;
  std::unordered_map<BlobId, BytesPtr> bytes;
  std::map<std::pair<BlobId, std::type_index>, std::shared_ptr<Slot>> objects;
  size_t total = 0;
  FetchFn fetch;

  std::shared_ptr<Slot> slot(BlobId id, std::type_index type) {
    std::lock_guard lock(mutex);
    auto& s = objects[{id, type}];
    if (!s) s = std::make_shared<Slot>();
    return s;
  }
};

BlobStore::BlobStore() : impl_(std::make_unique<Impl>()) {}
BlobStore::~BlobStore() = default;

BlobId BlobStore::put(Bytes bytes) { return put(std::make_shared<const Bytes>(std::move(bytes))); }

BlobId BlobStore::put(const void* data, size_t size) {
  const auto* p = static_cast<const uint8_t*>(data);
  return put(Bytes(p, p + size));
}

BlobId BlobStore::put(BytesPtr bytes) {
  if (!bytes) bytes = std::make_shared<const Bytes>();
  BlobId id = BlobId::of(bytes->data(), bytes->size());
  std::lock_guard lock(impl_->mutex);
  auto [it, inserted] = impl_->bytes.emplace(id, bytes);
  if (inserted) impl_->total += bytes->size();
  return id;
}

BlobStore::BytesPtr BlobStore::get(BlobId id) const {
  FetchFn fetch;
  {
    std::lock_guard lock(impl_->mutex);
    auto it = impl_->bytes.find(id);
    if (it != impl_->bytes.end()) return it->second;
    fetch = impl_->fetch;
  }
  if (fetch) {
    if (BytesPtr b = fetch(id)) {
      if (BlobId::of(b->data(), b->size()) != id)
        throw nytr::RuntimeError("polatsk: blob " + id.hex() + " arrived with the wrong content");
      std::lock_guard lock(impl_->mutex);
      auto [it, inserted] = impl_->bytes.emplace(id, b);
      if (inserted) impl_->total += b->size();
      return it->second;
    }
  }
  throw nytr::RuntimeError("polatsk: unknown blob " + id.hex() + " (it was never put into this store)");
}

bool BlobStore::contains(BlobId id) const {
  std::lock_guard lock(impl_->mutex);
  return impl_->bytes.count(id) != 0;
}

void BlobStore::erase(BlobId id) {
  std::lock_guard lock(impl_->mutex);
  if (auto it = impl_->bytes.find(id); it != impl_->bytes.end()) {
    impl_->total -= it->second->size();
    impl_->bytes.erase(it);
  }
  std::erase_if(impl_->objects, [id](const auto& kv) { return kv.first.first == id; });
}

size_t BlobStore::count() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->bytes.size();
}

size_t BlobStore::total_bytes() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->total;
}

bool BlobStore::has_materialised(BlobId id, std::type_index type) const {
  std::shared_ptr<Slot> s;
  {
    std::lock_guard lock(impl_->mutex);
    auto it = impl_->objects.find({id, type});
    if (it == impl_->objects.end()) return false;
    s = it->second;
  }
  std::lock_guard lock(s->mutex);
  return s->object != nullptr;
}

void BlobStore::set_fetcher(FetchFn fetch) {
  std::lock_guard lock(impl_->mutex);
  impl_->fetch = std::move(fetch);
}

std::shared_ptr<const void> BlobStore::materialise_erased(BlobId id, std::type_index type, const BuildFn& build) {
  std::shared_ptr<Slot> s = impl_->slot(id, type);
  std::lock_guard lock(s->mutex);
  if (s->object) return s->object;
  BytesPtr bytes = get(id);
  // Isolated: while the build waits inside its own parallel loops, this thread must not pick up
  // another task that asks for the same slot (it would lock the mutex it already holds).
  std::shared_ptr<const void> object;
  tbb::this_task_arena::isolate([&] { object = build(*bytes); });
  if (!object) throw nytr::RuntimeError("polatsk: building the object for blob " + id.hex() + " returned nothing");
  s->object = object;
  return object;
}

void BlobStore::put_materialised_erased(BlobId id, std::type_index type, std::shared_ptr<const void> object) {
  std::shared_ptr<Slot> s = impl_->slot(id, type);
  std::lock_guard lock(s->mutex);
  s->object = std::move(object);
}

}  // namespace polatsk
