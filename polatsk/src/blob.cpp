#include "polatsk/blob.h"

#include <tbb/task_arena.h>

#include <atomic>
#include <list>
#include <map>
#include <mutex>
#include <optional>
#include <unordered_map>

#include "core/error.h"
#include "core/file.h"
#include "core/log.h"
#include "polatsk/task.h"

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
  struct Entry {
    BytesPtr bytes;
    std::list<BlobId>::iterator used;  // its place in `lru`
  };
  mutable std::mutex mutex;
  std::unordered_map<BlobId, Entry> bytes;
  std::list<BlobId> lru;  // most recently used first
  std::map<std::pair<BlobId, std::type_index>, std::shared_ptr<Slot>> objects;
  size_t total = 0;
  size_t capacity = 0;            // 0: no bound
  size_t evictions = 0;           // guarded by mutex
  std::atomic<bool> over{false};  // total > capacity after the last trim (blobs in use): trim again
  FetchFn fetch;

  std::shared_ptr<Slot> slot(BlobId id, std::type_index type) {
    std::lock_guard lock(mutex);
    auto& s = objects[{id, type}];
    if (!s) s = std::make_shared<Slot>();
    return s;
  }

  // Adds a blob (or finds it) and marks it most recently used; mutex held.
  const BytesPtr& insert_locked(BlobId id, BytesPtr b) {
    auto [it, inserted] = bytes.try_emplace(id);
    if (inserted) {
      it->second.bytes = std::move(b);
      lru.push_front(id);
      it->second.used = lru.begin();
      total += it->second.bytes->size();
    } else {
      lru.splice(lru.begin(), lru, it->second.used);
    }
    return it->second.bytes;
  }

  void touch_locked(BlobId id) {
    if (auto it = bytes.find(id); it != bytes.end()) lru.splice(lru.begin(), lru, it->second.used);
  }

  void erase_locked(BlobId id) {
    if (auto it = bytes.find(id); it != bytes.end()) {
      total -= it->second.bytes->size();
      lru.erase(it->second.used);
      bytes.erase(it);
    }
    std::erase_if(objects, [id](const auto& kv) { return kv.first.first == id; });
  }

  // Held outside the store: its bytes, an object built from them, or a slot a thread is inside (a
  // build, a has_materialised). Copies of these pointers are only made under `mutex`, so use counts
  // of 1 read under it cannot grow behind our back.
  bool in_use_locked(BlobId id, const Entry& e) const {
    if (e.bytes.use_count() > 1) return true;
    for (const auto& [key, slot] : objects) {
      if (key.first != id) continue;
      if (slot.use_count() > 1 || slot->object.use_count() > 1) return true;
    }
    return false;
  }

  struct Evicted {
    BlobId id;
    size_t size;
  };
  // Least recently used first, unused blobs only, until the store fits its bound; mutex held. `keep`
  // (the blob just put or fetched) stays whatever holds it.
  std::vector<Evicted> trim_locked(std::optional<BlobId> keep = std::nullopt) {
    std::vector<Evicted> out;
    if (capacity == 0) return out;
    auto next = lru.end();  // the candidate is the one before it
    while (next != lru.begin() && total > capacity) {
      auto candidate = std::prev(next);
      BlobId id = *candidate;
      const Entry& e = bytes.at(id);
      if (id == keep || in_use_locked(id, e)) {
        next = candidate;
        continue;
      }
      out.push_back({id, e.bytes->size()});
      erase_locked(id);  // removes `candidate` from lru; `next` stays valid
      ++evictions;
    }
    over.store(capacity != 0 && total > capacity);
    return out;
  }

  // insert_locked then trim_locked under the mutex, the evictions reported after it; returns the
  // stored bytes (the ones already there when the blob was).
  BytesPtr insert_and_trim(BlobId id, BytesPtr b) {
    std::vector<Evicted> evicted;
    size_t held, bound;
    {
      std::lock_guard lock(mutex);
      b = insert_locked(id, std::move(b));
      evicted = trim_locked(id);
      held = total, bound = capacity;
    }
    report(evicted, held, bound);
    return b;
  }

  void report(const std::vector<Evicted>& evicted, size_t held, size_t bound) const {
    for (const auto& e : evicted)
      nytr::log::debug("polatsk: blob " + e.id.hex() + " evicted (" + std::to_string(e.size) +
                       " bytes, least recently used); the blob cache holds " + std::to_string(held) + " of " +
                       std::to_string(bound) + " bytes");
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
  impl_->insert_and_trim(id, std::move(bytes));
  return id;
}

BlobStore::BytesPtr BlobStore::get(BlobId id) const {
  FetchFn fetch;
  {
    std::lock_guard lock(impl_->mutex);
    auto it = impl_->bytes.find(id);
    if (it != impl_->bytes.end()) {
      impl_->lru.splice(impl_->lru.begin(), impl_->lru, it->second.used);
      return it->second.bytes;
    }
    fetch = impl_->fetch;
  }
  if (fetch) {
    SetupScope setup;
    if (BytesPtr b = fetch(id)) {
      if (BlobId::of(b->data(), b->size()) != id)
        throw nytr::RuntimeError("polatsk: blob " + id.hex() + " arrived with the wrong content");
      return impl_->insert_and_trim(id, std::move(b));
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
  impl_->erase_locked(id);
  impl_->over.store(impl_->capacity != 0 && impl_->total > impl_->capacity);
}

void BlobStore::set_capacity(size_t bytes) {
  std::vector<Impl::Evicted> evicted;
  size_t held;
  {
    std::lock_guard lock(impl_->mutex);
    impl_->capacity = bytes;
    evicted = impl_->trim_locked();
    held = impl_->total;
  }
  impl_->report(evicted, held, bytes);
}

size_t BlobStore::capacity() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->capacity;
}

size_t BlobStore::trim() {
  if (!impl_->over.load()) return 0;
  std::vector<Impl::Evicted> evicted;
  size_t held, bound;
  {
    std::lock_guard lock(impl_->mutex);
    evicted = impl_->trim_locked();
    held = impl_->total, bound = impl_->capacity;
  }
  impl_->report(evicted, held, bound);
  size_t n = 0;
  for (const auto& e : evicted) n += e.size;
  return n;
}

size_t BlobStore::evictions() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->evictions;
}

size_t BlobStore::count() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->bytes.size();
}

std::vector<BlobId> BlobStore::ids() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<BlobId> out;
  out.reserve(impl_->bytes.size());
  for (const auto& [id, e] : impl_->bytes) out.push_back(id);
  return out;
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
  SetupScope setup;  // waiting for another thread's build is setup too
  std::shared_ptr<Slot> s = impl_->slot(id, type);
  std::lock_guard lock(s->mutex);
  if (s->object) {
    std::lock_guard store_lock(impl_->mutex);  // lock order: a slot, then the store (never the reverse)
    impl_->touch_locked(id);
    return s->object;
  }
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
