// The cluster node: a ROUTER socket for clients and peers, worker threads for tasks, push gossip of
// the member list with heartbeat counters (polatsk/README.md, "Membership").
#include "polatsk/node.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <thread>

#include "core/error.h"
#include "core/log.h"
#include "polatsk/blob.h"
#include "polatsk/interrupt.h"
#include "polatsk/pool.h"
#include "polatsk/task.h"
#include "protocol.h"
#include "transport.h"

namespace polatsk {
namespace {

using net::Clock;
using wire::Header;
using wire::Type;

constexpr double kGossipEvery = 0.2;    // seconds between gossip rounds (heartbeat)
constexpr double kFailAfter = 2.0;      // a member whose heartbeat has not grown this long is dropped
constexpr double kFetchTimeout = 60.0;  // a blob chunk asked for and not answered in this long fails its tasks
constexpr double kForgetRoute = 60.0;   // a connection silent this long is forgotten (heard_)
constexpr long long kMaxBlobCacheMb = 1ll << 30;  // 1 PiB: anything larger is a typo

// A failure of this node rather than of the task (a blob that cannot be fetched, a task it does not
// link): the client re-issues the task elsewhere instead of failing the batch.
class NodeFault : public nytr::RuntimeError {
 public:
  using nytr::RuntimeError::RuntimeError;
};

std::string hex_route(const std::string& r) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (unsigned char c : r) s += d[c >> 4], s += d[c & 15];
  return s;
}

struct Job {
  std::string route;
  uint64_t batch = 0, task = 0;
  uint32_t attempt = 0;
  const TaskFn* fn = nullptr;
  TaskArgs args;
  std::shared_ptr<std::atomic<bool>> cancel;
  bool fine = false;
};

struct Outgoing {
  std::string route;
  Header header;
  std::vector<uint8_t> bytes;
  bool needs_worker = false;  // run on the main thread, it asked for a blob: hand it to a worker
};

// Thrown by a blob fetch on the main thread, which must stay free to receive the blob.
struct NeedsWorker {};

struct FetchWait {
  std::mutex mutex;
  std::condition_variable cv;
  bool finished = false;
  BlobStore::BytesPtr bytes;
  std::string error;
};

struct FetchRequest {
  std::string route;
  BlobId id;
  std::shared_ptr<FetchWait> wait;
  std::shared_ptr<std::atomic<bool>> cancel;  // of the task that waits
};

struct Fetching {
  std::string route;
  std::vector<uint8_t> data;
  uint64_t total = 0;
  std::vector<FetchRequest> waits;
  Clock::time_point last;
};

struct Peer {
  wire::Member member;
  Clock::time_point increased;
  std::unique_ptr<zmq::socket_t> out;
};

thread_local net::Wakeup* tl_wake = nullptr;
thread_local const std::string* tl_route = nullptr;
thread_local const std::shared_ptr<std::atomic<bool>>* tl_cancel = nullptr;
thread_local bool tl_inline = false;

class Node {
 public:
  explicit Node(const NodeOptions& o) : options_(o) {
    self_ = net::endpoint(o.listen, "--listen");
    std::string host = self_.substr(6, self_.rfind(':') - 6);
    if (host == "*" || host == "0.0.0.0" || host == "::" || host == "[::]")
      throw nytr::UsageError("--listen " + o.listen +
                             ": give the address other members reach this node at, not a wildcard");
    if (!o.join.empty()) seeds_.push_back(net::endpoint(o.join, "--join"));
    if (!o.keys.empty()) keys_ = net::load_keys(o.keys);
    if (!keys_.enabled()) {
      if (!net::is_loopback(self_))
        throw nytr::UsageError("--listen " + o.listen +
                               ": without --keys a node listens on loopback only (make keys with --make-keys DIR)");
      for (const auto& s : seeds_)
        if (!net::is_loopback(s))
          throw nytr::UsageError("--join " + o.join + ": without --keys, loopback members only");
    }
    if (o.speed_fraction <= 0 || o.speed_fraction > 1)
      throw nytr::UsageError("--speed must be in (0, 1], got " + std::to_string(o.speed_fraction));
    if (o.threads < 0) throw nytr::UsageError("--threads must be 0 (all cores) or more");
    if (o.blob_cache_mb < 0 || o.blob_cache_mb > kMaxBlobCacheMb)
      throw nytr::UsageError("--blob-cache must be 1.." + std::to_string(kMaxBlobCacheMb) + " MiB, got " +
                             std::to_string(o.blob_cache_mb));
    blob_cache_mb_ = o.blob_cache_mb > 0 ? o.blob_cache_mb : default_blob_cache_mb();
    blobs_.set_capacity(size_t(blob_cache_mb_) << 20);
    threads_ = o.threads > 0 ? o.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    speed_ = net::calibrate() * o.speed_fraction;
  }

  ~Node() { stop_workers(); }

  void stop_workers() {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
      for (auto& j : queue_) j.cancel->store(true);
      queue_.clear();
    }
    cv_.notify_all();
    fail_fetches("the node is stopping");
    for (auto& t : workers_)
      if (t.joinable()) t.join();
    workers_.clear();
  }

  int run() {
    if (keys_.enabled()) {
      zap_ = std::make_unique<zmq::socket_t>(ctx_, zmq::socket_type::rep);
      zap_->bind("inproc://zeromq.zap.01");
    }
    router_ = zmq::socket_t(ctx_, zmq::socket_type::router);
    router_.set(zmq::sockopt::linger, 0);
    router_.set(zmq::sockopt::sndhwm, 100000);
    router_.set(zmq::sockopt::rcvhwm, 100000);
    net::secure_server(router_, keys_);
    try {
      router_.bind(self_);
    } catch (const zmq::error_t& e) {
      throw nytr::RuntimeError("polatsk-node: cannot listen on " + self_ + ": " + e.what());
    }
    blobs_.set_fetcher([this](BlobId id) { return fetch(id); });

    nytr::log::info(
        "listening on " + self_ + ", " + std::to_string(threads_) + " threads, speed " + std::to_string(speed_) +
        ", blob cache " + std::to_string(blob_cache_mb_) + " MiB" +
        (keys_.enabled() ? ", CURVE keys from " + keys_.dir : ", no keys: loopback only, traffic not encrypted"));
    if (!seeds_.empty()) nytr::log::info("joining through " + seeds_.front());
    for (const auto& s : seeds_) seed_sockets_.push_back(connect(s));

    for (int i = 0; i < threads_; ++i) workers_.emplace_back([this, i] { work(i); });

    InterruptGuard guard;
    auto next_gossip = Clock::now();
    while (!interrupt_requested()) {
      std::vector<net::WaitItem> items = {{{router_.handle(), 0, ZMQ_POLLIN, 0}, router_quiet_}, {wake_.item()}};
      if (zap_) items.push_back({{zap_->handle(), 0, ZMQ_POLLIN, 0}});
      auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(next_gossip - Clock::now());
      net::wait(items, std::max(std::chrono::milliseconds(0), wait));
      if (items[0].item.revents & ZMQ_POLLIN) drain_router_and_start();
      if (items[1].item.revents & ZMQ_POLLIN) drain_wake();
      if (zap_ && (items[2].item.revents & ZMQ_POLLIN)) answer_zap();
      if (Clock::now() >= next_gossip) {
        abandon_silent_fetches();
        gossip_round();
        next_gossip = Clock::now() + std::chrono::milliseconds(int(kGossipEvery * 1000));
      }
    }
    nytr::log::info("stopping (signal " + std::to_string(interrupt_signal()) + ")");
    stop_workers();
    return 0;
  }

 private:
  std::unique_ptr<zmq::socket_t> connect(const std::string& address) {
    auto s = std::make_unique<zmq::socket_t>(ctx_, zmq::socket_type::dealer);
    s->set(zmq::sockopt::linger, 0);
    s->set(zmq::sockopt::sndhwm, 16);
    s->set(zmq::sockopt::immediate, 1);
    net::secure_client(*s, keys_);
    s->connect(address);
    return s;
  }

  wire::Member self_member() const {
    wire::Member m;
    m.address = self_;
    m.heartbeat = heartbeat_;
    m.threads = uint32_t(threads_);
    m.speed = float(speed_);
    m.load = uint32_t(load_.load());
    m.done = done_.load();
    return m;
  }

  std::vector<uint8_t> member_list() const {
    std::vector<wire::Member> list{self_member()};
    for (const auto& [addr, p] : peers_) {
      wire::Member m = p.member;
      m.age = net::seconds_since(p.increased);
      list.push_back(m);
    }
    return wire::encode_members(list);
  }

  void merge(const std::vector<wire::Member>& list) {
    for (const auto& e : list) {
      if (e.address == self_ || e.age > kFailAfter) continue;
      if (auto t = tombstones_.find(e.address); t != tombstones_.end()) {
        if (e.heartbeat <= t->second) continue;
        tombstones_.erase(t);
      }
      auto it = peers_.find(e.address);
      if (it == peers_.end()) {
        Peer p{e, Clock::now(), connect(e.address)};
        p.member.age = 0;
        nytr::log::info("member joined: " + e.address + " (" + std::to_string(e.threads) + " threads)");
        peers_.emplace(e.address, std::move(p));
      } else if (e.heartbeat > it->second.member.heartbeat) {
        it->second.member = e;
        it->second.increased = Clock::now();
      }
    }
  }

  void gossip_round() {
    ++heartbeat_;
    for (auto it = peers_.begin(); it != peers_.end();) {
      double silent = net::seconds_since(it->second.increased);
      if (silent > kFailAfter) {
        nytr::log::info("member dropped: " + it->first + " (no heartbeat for " + std::to_string(silent).substr(0, 4) +
                        " s)");
        tombstones_[it->first] = it->second.member.heartbeat;
        it = peers_.erase(it);
      } else {
        ++it;
      }
    }
    std::vector<uint8_t> list = member_list();
    std::span<const uint8_t> frames[] = {list};
    Header h{Type::gossip};
    for (auto& [addr, p] : peers_) net::send(*p.out, "", h, frames);
    // Until the cluster answers, keep telling the address we were given about ourselves.
    if (!seeds_.empty() && !heard_gossip_)
      for (auto& s : seed_sockets_) net::send(*s, "", h, frames);
  }

  void refuse(const std::string& route, const std::string& why) {
    // A sender is identified by its connection; each is reported once.
    if (refused_.insert(route).second) nytr::log::warn("dropping peer " + hex_route(route).substr(0, 10) + ": " + why);
  }

  void drain_router() {
    bool tried_inline = false;
    router_quiet_ = false;
    for (int n = 0; n < 10000; ++n) {
      net::Received r = net::receive(router_, true);
      if (!r.ok) {
        if (r.error.empty()) {
          router_quiet_ = true;
          return;
        }
        refuse(r.message.route, r.error);
        continue;
      }
      handle(r.message);
      if (!tried_inline && arrived_.size() == 1) {
        tried_inline = true;
        run_inline();
      }
    }
  }

  void drain_router_and_start() {
    drain_router();
    start_arrived();
  }

  void reply(const std::string& route, Header h, std::span<const uint8_t> bytes) {
    std::span<const uint8_t> frames[] = {bytes};
    send_router(route, h, frames);
  }

  // Every message on router_ goes through here (see ClusterPool::send_to).
  void send_router(const std::string& route, const Header& h, std::span<const std::span<const uint8_t>> frames = {}) {
    router_quiet_ = false;
    net::send(router_, route, h, frames);
  }

  void handle(net::Message& m) {
    const Header& h = m.header;
    if (refused_.count(m.route)) return;
    heard_[m.route] = Clock::now();
    switch (h.type) {
      case Type::hello:
      case Type::status: {
        std::vector<uint8_t> list = member_list();
        reply(m.route, Header{Type::members}, list);
        return;
      }
      case Type::gossip: {
        if (m.frames.size() != 1) return refuse(m.route, "gossip without its member list");
        try {
          merge(wire::decode_members(m.frame(0)));
          heard_gossip_ = true;
        } catch (const nytr::Error& e) {
          refuse(m.route, e.what());
        }
        return;
      }
      case Type::task:
        return accept_task(m);
      case Type::cancel: {
        {
          std::lock_guard lock(mutex_);
          auto key = std::make_pair(m.route, h.a);
          if (auto it = cancels_.find(key); it != cancels_.end()) it->second->store(true);
          std::erase_if(queue_, [&](const Job& j) { return j.route == m.route && j.batch == h.a; });
          load_.store(int(queue_.size()) + running_);
        }
        abandon_fetches([](const FetchRequest& r) { return r.cancel->load(); }, "the task was cancelled");
        return;
      }
      case Type::ping: {
        Header p{Type::pong};
        p.a = h.a;
        p.b = uint64_t(load_.load());
        p.c = uint32_t(threads_);
        send_router(m.route, p);
        return;
      }
      case Type::blob_chunk:
        return chunk(m);
      default:
        return refuse(m.route, "unexpected " + wire::type_name(h.type) + " message");
    }
  }

  void accept_task(net::Message& m) {
    const Header& h = m.header;
    if (m.frames.size() != 2)
      return refuse(m.route, "task message with " + std::to_string(m.frames.size()) + " frames");
    auto name_bytes = m.frame(0);
    if (name_bytes.empty() || name_bytes.size() > wire::kMaxTaskName || m.frames[1].size() > kMaxArgBytes)
      return refuse(m.route, "task name or argument record of impossible size");
    std::string name(reinterpret_cast<const char*>(name_bytes.data()), name_bytes.size());
    if (!has_task(name)) {
      Header f{Type::failure, 1, h.a, h.b, uint32_t(nytr::ExitCode::runtime)};
      std::string msg = "node " + self_ + " does not link task '" + name + "'";
      reply(m.route, f, net::bytes_of(msg));
      return;
    }
    Job j;
    j.route = m.route;
    j.batch = h.a;
    j.task = h.b;
    j.attempt = h.c;
    j.fn = &find_task(name);
    j.args = TaskArgs::from_bytes(m.frame(1));
    {
      std::lock_guard lock(mutex_);
      auto& c = cancels_[{m.route, h.a}];
      if (!c) {
        c = std::make_shared<std::atomic<bool>>(false);
        if (cancels_.size() > 256) cancels_.erase(cancels_.begin());  // old batches
      }
      j.cancel = c;
    }
    j.fine = task_grain(name) == Grain::fine;
    arrived_.push_back(std::move(j));
  }

  // The first task of a drain of the socket, when it is fine and the node idle, runs right here and
  // its result leaves before the socket is read on (no hand-over to a worker and back, and the read
  // that finds the socket empty comes after the reply: the seed's latency case). The workers are
  // idle meanwhile, so no more tasks run at once than the node has threads.
  void run_inline() {
    if (!arrived_[0].fine) return;
    {
      std::lock_guard lock(mutex_);
      if (!queue_.empty() || running_ != 0) return;
    }
    Job j = std::move(arrived_[0]);
    arrived_.clear();
    tl_inline = true;
    Outgoing out = execute(j, 0);
    tl_inline = false;
    if (!out.needs_worker) {
      reply(out.route, out.header, out.bytes);
      blobs_.trim();
      return;
    }
    arrived_.push_back(std::move(j));  // it needs a blob: fetching waits for this thread
  }

  // The other tasks of one drain of the socket go to the workers.
  void start_arrived() {
    if (arrived_.empty()) return;
    {
      std::lock_guard lock(mutex_);
      for (auto& j : arrived_) queue_.push_back(std::move(j));
      load_.store(int(queue_.size()) + running_);
    }
    arrived_.clear();
    cv_.notify_all();
  }

  // Runs one job on this thread; the message to send back.
  Outgoing execute(Job& j, int index) {
    Outgoing out;
    out.route = j.route;
    out.header.a = j.batch;
    out.header.b = j.task;
    tl_route = &j.route;
    tl_cancel = &j.cancel;
    auto start = Clock::now();
    SetupScope::take_thread_seconds();
    try {
      if (j.cancel->load()) throw Cancelled();
      TaskContext ctx(j.task, index, threads_, blobs_, *j.cancel);
      out.bytes = (*j.fn)(ctx, j.args);
      double seconds = net::seconds_since(start);
      if (options_.speed_fraction < 1)
        std::this_thread::sleep_for(std::chrono::duration<double>(seconds * (1 / options_.speed_fraction - 1)));
      // The run time placement learns from: without the setup (SetupScope), slowed as the rest.
      double setup = SetupScope::take_thread_seconds() / options_.speed_fraction;
      out.header.type = Type::result;
      out.header.c = uint32_t(std::clamp((net::seconds_since(start) - setup) * 1e6, 0.0, 4e9));
      ++done_;
    } catch (const NeedsWorker&) {
      out.needs_worker = true;
    } catch (const Cancelled&) {
      out.header = Header{Type::failure, 2, j.batch, j.task, uint32_t(nytr::ExitCode::runtime)};
      out.bytes.clear();
    } catch (const NodeFault& e) {
      out.header = Header{Type::failure, 1, j.batch, j.task, uint32_t(nytr::ExitCode::runtime)};
      std::string msg = e.what();
      out.bytes.assign(msg.begin(), msg.end());
    } catch (const nytr::Error& e) {
      out.header = Header{Type::failure, 0, j.batch, j.task, uint32_t(e.code())};
      std::string msg = e.what();
      out.bytes.assign(msg.begin(), msg.end());
    } catch (const std::exception& e) {
      out.header = Header{Type::failure, 0, j.batch, j.task, uint32_t(nytr::ExitCode::runtime)};
      std::string msg = e.what();
      out.bytes.assign(msg.begin(), msg.end());
    }
    tl_route = nullptr;
    tl_cancel = nullptr;
    return out;
  }

  void work(int index) {
    tl_wake = &wake_;
    for (;;) {
      Job j;
      {
        std::unique_lock lock(mutex_);
        cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
        if (stopping_) break;
        j = std::move(queue_.front());
        queue_.pop_front();
        ++running_;
        load_.store(int(queue_.size()) + running_);
      }
      Outgoing out = execute(j, index);
      blobs_.trim();  // the task may have left the blob cache over its bound with blobs no one holds now
      bool first;
      {
        std::lock_guard lock(mutex_);
        first = outbox_.empty();  // the main loop sends the whole outbox at once
        outbox_.push_back(std::move(out));
        --running_;
        load_.store(int(queue_.size()) + running_);
      }
      if (first) wake_.notify();
    }
    tl_wake = nullptr;
  }

  BlobStore::BytesPtr fetch(BlobId id) {
    if (tl_inline) throw NeedsWorker{};
    if (!tl_route || !tl_wake || !tl_cancel) throw NodeFault("blob " + id.hex() + " is not on this node");
    auto wait = std::make_shared<FetchWait>();
    {
      std::lock_guard lock(mutex_);
      // Once the node stops, nobody serves the request (fail_fetches has run): fail now, not in 60 s.
      if (stopping_) throw NodeFault("blob " + id.hex() + ": the node is stopping");
      fetch_requests_.push_back({*tl_route, id, wait, *tl_cancel});
    }
    tl_wake->notify();
    std::unique_lock lock(wait->mutex);
    if (!wait->cv.wait_for(lock, std::chrono::duration<double>(kFetchTimeout), [&] { return wait->finished; }))
      throw NodeFault("blob " + id.hex() + " did not arrive within " + std::to_string(int(kFetchTimeout)) + " s");
    if ((*tl_cancel)->load()) throw Cancelled();
    if (!wait->bytes) throw NodeFault("blob " + id.hex() + ": " + wait->error);
    return wait->bytes;
  }

  static void finish(const std::shared_ptr<FetchWait>& w, BlobStore::BytesPtr bytes, const std::string& error) {
    std::lock_guard lock(w->mutex);
    w->finished = true;
    w->bytes = std::move(bytes);
    w->error = error;
    w->cv.notify_all();
  }

  void fail_fetches(const std::string& why) {
    abandon_fetches([](const FetchRequest&) { return true; }, why);
  }

  // Ends the waits that `which` picks with `why` (main thread). A blob whose waits are all gone is
  // no longer fetched: chunks that still arrive for it are ignored as unasked.
  template <class Which>
  void abandon_fetches(Which which, const std::string& why) {
    auto ends = [&](const FetchRequest& r) {
      if (!which(r)) return false;
      finish(r.wait, nullptr, why);
      return true;
    };
    for (auto it = fetching_.begin(); it != fetching_.end();) {
      std::erase_if(it->second.waits, ends);
      it = it->second.waits.empty() ? fetching_.erase(it) : std::next(it);
    }
    std::lock_guard lock(mutex_);
    std::erase_if(fetch_requests_, ends);
  }

  // Fetches from a client that has sent nothing for kFailAfter fail: it pings every node it uses
  // several times a second while a batch runs, and cancels its tasks when the batch ends, so its
  // silence means it stopped or died. The task fails as a fault of this node (its client, if alive,
  // re-issues it), and the thread it held is free for other clients' work.
  // A blob that other clients' tasks wait for too is fetched again from one of them.
  void abandon_silent_fetches() {
    auto silent = [&](const std::string& route) {
      auto it = heard_.find(route);
      return it == heard_.end() || net::seconds_since(it->second) > kFailAfter;
    };
    abandon_fetches([&](const FetchRequest& r) { return silent(r.route); },
                    "its client sent nothing for " + std::to_string(int(kFailAfter)) + " s");
    for (auto& [hash, f] : fetching_)
      if (silent(f.route)) {
        f.route = f.waits.front().route;
        f.data.clear();
        request_chunk(hash, f);
      }
    for (auto it = heard_.begin(); it != heard_.end();)
      it = net::seconds_since(it->second) > kForgetRoute ? heard_.erase(it) : std::next(it);
  }

  void request_chunk(uint64_t hash, Fetching& f) {
    Header g{Type::blob_get};
    g.a = hash;
    g.b = f.data.size();
    f.last = Clock::now();
    send_router(f.route, g);
  }

  void drain_wake() {
    wake_.clear();
    std::vector<Outgoing> out;
    std::vector<FetchRequest> requests;
    {
      std::lock_guard lock(mutex_);
      out.swap(outbox_);
      requests.swap(fetch_requests_);
    }
    for (auto& o : out) reply(o.route, o.header, o.bytes);
    for (auto& r : requests) {
      if (blobs_.contains(r.id)) {
        finish(r.wait, blobs_.get(r.id), "");
        continue;
      }
      if (r.cancel->load()) {
        finish(r.wait, nullptr, "the task was cancelled");
        continue;
      }
      auto [it, fresh] = fetching_.try_emplace(r.id.hash);
      it->second.waits.push_back(r);
      if (fresh) {
        it->second.route = r.route;
        request_chunk(r.id.hash, it->second);
      }
    }
    // A fetch whose client stopped answering fails its tasks (the client re-issues them elsewhere).
    for (auto it = fetching_.begin(); it != fetching_.end();) {
      if (net::seconds_since(it->second.last) > kFetchTimeout) {
        for (auto& w : it->second.waits) finish(w.wait, nullptr, "no answer from the client");
        it = fetching_.erase(it);
      } else {
        ++it;
      }
    }
  }

  void chunk(net::Message& m) {
    const Header& h = m.header;
    auto it = fetching_.find(h.a);
    if (it == fetching_.end() || it->second.route != m.route) return;  // late or unasked: ignore
    Fetching& f = it->second;
    if (h.c == 1) {
      for (auto& w : f.waits) finish(w.wait, nullptr, "the client does not hold it");
      fetching_.erase(it);
      return;
    }
    if (m.frames.size() != 2 || m.frames[0].size() != 8 || h.b != f.data.size())
      return refuse(m.route, "malformed blob chunk");
    uint64_t total = 0;
    std::memcpy(&total, m.frames[0].data(), 8);
    auto bytes = m.frame(1);
    if (total > (uint64_t(1) << 40) || f.data.size() + bytes.size() > total || (bytes.empty() && total != 0))
      return refuse(m.route, "blob chunk beyond the announced size");
    f.total = total;
    f.data.insert(f.data.end(), bytes.begin(), bytes.end());
    if (f.data.size() < total) return request_chunk(h.a, f);
    BlobId id{h.a};
    auto waits = std::move(f.waits);
    auto data = std::make_shared<const BlobStore::Bytes>(std::move(f.data));
    fetching_.erase(it);
    if (BlobId::of(data->data(), data->size()) != id) {
      for (auto& w : waits) finish(w.wait, nullptr, "arrived with the wrong content hash");
      return;
    }
    blobs_.put(data);
    nytr::log::debug("blob " + id.hex() + " fetched (" + std::to_string(data->size()) + " bytes)");
    for (auto& w : waits) finish(w.wait, data, "");
  }

  void answer_zap() {
    std::vector<zmq::message_t> req;
    for (;;) {
      zmq::message_t part;
      if (!zap_->recv(part, zmq::recv_flags::dontwait)) return;
      bool more = part.more();
      req.push_back(std::move(part));
      if (!more) break;
    }
    auto str = [&](size_t i) { return i < req.size() ? req[i].to_string() : std::string(); };
    bool ok = false;
    std::string key;
    if (req.size() >= 7 && str(5) == "CURVE" && req[6].size() == 32) {
      char z85[41];
      zmq_z85_encode(z85, static_cast<const uint8_t*>(req[6].data()), 32);
      key = z85;
      ok = keys_.authorized.count(key) != 0;
    }
    if (!ok)
      nytr::log::warn("refused a connection from " + str(3) + ": public key " + (key.empty() ? "missing" : key) +
                      " is not in " + keys_.dir + "/authorized_keys");
    std::vector<std::string> rep = {"1.0", str(1), ok ? "200" : "400", ok ? "OK" : "key not authorized", "", ""};
    for (size_t i = 0; i < rep.size(); ++i)
      zap_->send(zmq::buffer(rep[i]), i + 1 < rep.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
  }

  NodeOptions options_;
  std::string self_;
  std::vector<std::string> seeds_;
  net::Keys keys_;
  int threads_ = 1;
  double speed_ = 1;
  long long blob_cache_mb_ = 0;
  zmq::context_t ctx_;
  zmq::socket_t router_;
  bool router_quiet_ = false;  // its last operation was a receive that found it empty (net::WaitItem)
  net::Wakeup wake_;           // a worker finished a task or wants a blob
  std::unique_ptr<zmq::socket_t> zap_;
  std::vector<std::unique_ptr<zmq::socket_t>> seed_sockets_;
  std::map<std::string, Peer> peers_;
  std::map<std::string, uint64_t> tombstones_;
  std::set<std::string> refused_;
  uint64_t heartbeat_ = 0;
  bool heard_gossip_ = false;
  BlobStore blobs_;

  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Job> queue_;
  int running_ = 0;
  bool stopping_ = false;
  std::map<std::pair<std::string, uint64_t>, std::shared_ptr<std::atomic<bool>>> cancels_;
  std::vector<Outgoing> outbox_;
  std::vector<Job> arrived_;  // main thread only
  std::vector<FetchRequest> fetch_requests_;
  std::map<uint64_t, Fetching> fetching_;
  std::map<std::string, Clock::time_point> heard_;  // route -> when it last sent a message (main thread)
  std::atomic<int> load_{0};
  std::atomic<uint64_t> done_{0};
  std::vector<std::thread> workers_;
};

}  // namespace

long long default_blob_cache_mb() {
  long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  long long mb = pages > 0 && page > 0 ? (long long)(pages)*page / 4 / (1 << 20) : 0;
  return std::max(mb, 256ll);
}

int run_node(const NodeOptions& options) {
  Node node(options);
  return node.run();
}

std::vector<NodeStatus> cluster_status(const std::string& address, const std::string& keys, double timeout_seconds) {
  std::string ep = net::endpoint(address, "--status");
  net::Keys k;
  if (!keys.empty()) k = net::load_keys(keys);
  zmq::context_t ctx;
  zmq::socket_t s(ctx, zmq::socket_type::dealer);
  s.set(zmq::sockopt::linger, 0);
  net::secure_client(s, k);
  s.connect(ep);
  auto start = Clock::now();
  bool sent = false;
  while (net::seconds_since(start) < timeout_seconds) {
    if (!sent) sent = net::send(s, "", Header{Type::status}) > 0;
    zmq::pollitem_t item{s.handle(), 0, ZMQ_POLLIN, 0};
    net::poll(&item, 1, std::chrono::milliseconds(50));
    if (!(item.revents & ZMQ_POLLIN)) continue;
    net::Received r = net::receive(s, false);
    if (!r.ok) throw nytr::RuntimeError("polatsk: " + ep + " answered with a bad message: " + r.error);
    if (r.message.header.type != Type::members || r.message.frames.size() != 1)
      throw nytr::RuntimeError("polatsk: " + ep + " answered with a " + wire::type_name(r.message.header.type) +
                               " message instead of its member list");
    std::vector<NodeStatus> out;
    for (const auto& m : wire::decode_members(r.message.frame(0)))
      out.push_back({m.address, m.threads, m.speed, m.load, m.done, m.age});
    return out;
  }
  throw nytr::RuntimeError("polatsk: no answer from " + ep + " within " + std::to_string(timeout_seconds).substr(0, 3) +
                           " s (is a polatsk-node listening there" + (keys.empty() ? "" : ", with the same keys") +
                           "?)");
}

void make_cluster_keys(const std::string& dir) { net::make_keys(dir); }

}  // namespace polatsk
