// Cluster backend: the process that calls run() owns its batch (as a Ray owner does): it places every
// task on a node or on its own threads, re-issues what a dead or stalled node held, speculatively
// copies stragglers, and delivers each task's first result only (polatsk/README.md).
#include "cluster_pool.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <future>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <thread>
#include <tuple>
#include <unordered_set>

#include "core/error.h"
#include "core/log.h"
#include "placement.h"
#include "polatsk/interrupt.h"
#include "protocol.h"
#include "transport.h"

namespace polatsk {
namespace {

using net::Clock;
using wire::Header;
using wire::Type;

constexpr double kPingEvery = 0.25;     // seconds between pings to each node
constexpr int kCloseLinger = 200;       // milliseconds the last messages may take to leave at the end
constexpr double kDeadAfter = 2.0;      // a node silent this long is dropped and its tasks re-issued
constexpr double kMembersEvery = 0.5;   // seconds between membership refreshes
constexpr double kSeedTimeout = 3.0;    // the first node must answer within this
constexpr double kNoNodeTimeout = 6.0;  // without local work: a batch with no usable node this long fails
constexpr int kFineDepth =
    512;  // fine tasks in flight per remote thread: hides the round trip (64: 141k sin() tasks/s, 512: 238k)

double fmt_ms(double s) { return s * 1000.0; }

struct LocalJob {
  uint64_t batch;
  TaskId task;
  const TaskFn* fn;
  TaskArgs args;
  std::shared_ptr<std::atomic<bool>> cancel;
};

struct LocalDone {
  uint64_t batch;
  TaskId task;
  std::vector<uint8_t> bytes;
  double seconds;
  std::exception_ptr error;
  bool cancelled;
};

struct NodeState {
  std::string address;  // "local" for this process
  std::unique_ptr<zmq::socket_t> sock;
  bool alive = false;   // answered since connecting
  bool banned = false;  // sent garbage: never used again
  Clock::time_point heard, connected, pinged;
  uint32_t threads = 0;
  double speed = 0;
  int inflight = 0;
  std::unordered_set<TaskId> given;      // tasks of the current batch it holds
  uint64_t results = 0;                  // results delivered from it in the current batch
  bool warm = false;                     // has returned a result of the current batch
  bool needs_setup = false;              // this process holds blobs it has not fetched (at the batch's start)
  std::unordered_set<uint64_t> fetched;  // blobs it asked this process for
  bool quiet = false;                    // the last operation on sock was a receive that found it empty (net::WaitItem)
};

struct Holder {
  int node;
  Clock::time_point start;
  double extra = 0;   // seconds of a cold start predicted beyond the run time
  bool cold = false;  // given before its node delivered a result of the batch (placement::Predictor::cold)
};

struct TaskState {
  bool done = false;
  int failed_on = -1;  // a node where the task failed: it is run here to tell its fault from the task's
  std::string failure;
  std::vector<Holder> holders;
};

class ClusterPool final : public Pool {
 public:
  ClusterPool(const PoolOptions& o)
      : seed_(net::endpoint(o.cluster, "--cluster")),
        blobs_(o.blobs ? o.blobs : std::make_shared<BlobStore>()),
        rng_(std::random_device{}()) {
    if (!o.keys.empty()) keys_ = net::load_keys(o.keys);
    if (!keys_.enabled() && !net::is_loopback(seed_))
      throw nytr::UsageError("--cluster " + o.cluster +
                             ": without keys (--cluster-keys DIR) the cluster is reachable on loopback only");
    batch_ = rng_() & 0xffffffff00000000ull;
    // This process's speed is measured while the cluster answers (the handshake below is mostly
    // waiting): 10 ms beside the handshake, not 30 ms before it.
    std::future<double> speed = std::async(std::launch::async, [] { return net::calibrate(0.01); });
    int threads = o.threads > 0 ? o.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    NodeState local;
    local.address = "local";
    local.alive = o.local_work;
    local_work_ = o.local_work;
    local.threads = uint32_t(threads);
    nodes_.push_back(std::move(local));

    for (int i = 0; i < (local_work_ ? threads : 0); ++i)
      workers_.emplace_back([this, i, threads] { work(i, threads); });

    int seed = add_node(seed_);
    auto start = Clock::now();
    while (!nodes_[seed].alive && net::seconds_since(start) < kSeedTimeout) {
      ping(nodes_[seed]);
      poll(50);
    }
    if (!nodes_[seed].alive) {
      shutdown();
      throw nytr::RuntimeError("polatsk: no answer from " + seed_ + " within " + std::to_string(int(kSeedTimeout)) +
                               " s (is a polatsk-node listening there" +
                               (keys_.enabled() ? ", and does it accept these keys?" : "?") + ")");
    }
    ask_members(nodes_[seed]);
    // Give the member list a moment to arrive, so the first batch sees the whole cluster.
    auto settle = Clock::now();
    while (!members_heard_ && net::seconds_since(settle) < 0.5) poll(20);
    // ... and the members it names a moment to answer (a ping fails until the connection is up).
    settle = Clock::now();
    for (;;) {
      bool all = true;
      for (size_t i = 1; i < nodes_.size(); ++i)
        if (nodes_[i].sock && !nodes_[i].alive) {
          all = false;
          if (net::seconds_since(nodes_[i].pinged) > 0.02) ping(nodes_[i]);
        }
      if (all || net::seconds_since(settle) > 0.5) break;
      poll(5);
    }
    nodes_[0].speed = speed.get();
    predictor_.set_speed(0, nodes_[0].speed);
    nytr::log::debug("polatsk: " + describe() + (keys_.enabled() ? ", CURVE" : ", no keys (loopback only)"));
  }

  ~ClusterPool() override { shutdown(); }

  int worker_count() const override {
    int n = 0;
    for (size_t i = 0; i < nodes_.size(); ++i)
      if (usable(int(i))) n += int(nodes_[i].threads);
    return n;
  }
  BlobStore& blobs() override { return *blobs_; }
  std::string describe() const override {
    int alive = 0;
    for (size_t i = 1; i < nodes_.size(); ++i) alive += nodes_[i].alive && !nodes_[i].banned;
    return "cluster " + seed_ + ", " + std::to_string(alive) + (alive == 1 ? " node" : " nodes") + " + this process, " +
           std::to_string(worker_count()) + " threads";
  }

  RunStatus run(std::vector<Task> tasks, ResultFn on_result, nytr::ProgressFn progress) override;

 private:
  int add_node(const std::string& address) {
    NodeState s;
    s.address = address;
    connect(s);
    nodes_.push_back(std::move(s));
    return int(nodes_.size() - 1);
  }

  void connect(NodeState& s) {
    s.sock = std::make_unique<zmq::socket_t>(ctx_, zmq::socket_type::dealer);
    s.sock->set(zmq::sockopt::linger, 0);
    s.sock->set(zmq::sockopt::sndhwm, 200000);
    s.sock->set(zmq::sockopt::rcvhwm, 200000);
    s.sock->set(zmq::sockopt::immediate, 1);
    net::secure_client(*s.sock, keys_);
    s.sock->connect(s.address);
    s.connected = s.heard = Clock::now();
    s.alive = false;
    s.quiet = false;
  }

  // Every message to a node goes through here: a send may process the socket's pending commands
  // (ZeroMQ does so about once a millisecond), after which its descriptor no longer signals them.
  size_t send_to(NodeState& s, const Header& h, std::span<const std::span<const uint8_t>> frames = {}) {
    s.quiet = false;
    return net::send(*s.sock, "", h, frames);
  }

  void ping(NodeState& s) {
    if (!s.sock || s.banned) return;
    Header h{Type::ping};
    h.a = ++ping_seq_;
    counters_.bytes_out += send_to(s, h);
    s.pinged = Clock::now();
  }

  void ask_members(NodeState& s) {
    if (s.sock) counters_.bytes_out += send_to(s, Header{Type::hello});
  }

  // Drops a node for the rest of the pool's life (garbage) or until it answers again (silence).
  void drop(int i, const std::string& why, bool ban) {
    NodeState& s = nodes_[i];
    if (s.banned) return;
    nytr::log::warn("polatsk: dropping node " + s.address + ": " + why);
    ++counters_.dropped_nodes;
    s.alive = false;
    s.banned = ban;
    s.sock.reset();
    s.fetched.clear();  // it may come back as another process, with another cache
    release_all(i);
    if (!ban) dead_since_[i] = Clock::now();
  }

  // Every task node i held goes back to the queue unless another copy still runs.
  void release_all(int i) {
    NodeState& s = nodes_[i];
    for (TaskId t : s.given) {
      if (t >= state_.size()) continue;
      TaskState& ts = state_[t];
      std::erase_if(ts.holders, [i](const Holder& h) { return h.node == i; });
      if (!ts.done && ts.holders.empty()) {
        pending_.push_front(t);
        ++counters_.reissued;
      }
    }
    s.given.clear();
    s.inflight = 0;
  }

  void poll(int timeout_ms) {
    wait_items_.assign(1, {wake_.item(), false});
    wait_which_.assign(1, -1);
    for (size_t i = 1; i < nodes_.size(); ++i)
      if (nodes_[i].sock && !nodes_[i].banned) {
        wait_items_.push_back({{nodes_[i].sock->handle(), 0, ZMQ_POLLIN, 0}, nodes_[i].quiet});
        wait_which_.push_back(int(i));
      }
    net::wait(wait_items_, std::chrono::milliseconds(timeout_ms));
    listened_ = Clock::now();
    if (wait_items_[0].item.revents & ZMQ_POLLIN) drain_local();
    for (size_t k = 1; k < wait_items_.size(); ++k)
      if (wait_items_[k].item.revents & ZMQ_POLLIN) drain_node(wait_which_[k]);
  }

  void drain_node(int i) {
    nodes_[i].quiet = false;
    for (int n = 0; n < 4096; ++n) {
      if (!nodes_[i].sock) return;
      net::Received r = net::receive(*nodes_[i].sock, false);
      counters_.bytes_in += r.bytes;
      if (!r.ok) {
        if (!r.error.empty()) return drop(i, "sent a bad message (" + r.error + ")", true);
        nodes_[i].quiet = true;
        return;
      }
      handle(i, r.message);
      // The batch's last result is in: return to the caller now. Reading on until the socket is empty
      // would cost two system calls on the single-call path, and zmq_poll reports what is left.
      if (running_ && done_ == state_.size()) return;
    }
  }

  void handle(int i, net::Message& m) {
    NodeState& s = nodes_[i];
    const Header& h = m.header;
    s.heard = Clock::now();
    if (!s.alive) {
      s.alive = true;
      dead_since_.erase(i);
      if (running_) nytr::log::debug("polatsk: node " + s.address + " joined the batch");
    }
    switch (h.type) {
      case Type::pong:
        s.threads = std::max<uint32_t>(1, std::min<uint32_t>(h.c, 4096));
        return;
      case Type::members:
        return merge_members(i, m);
      case Type::result:
      case Type::failure:
        return on_remote_result(i, m);
      case Type::blob_get:
        return serve_blob(i, h);
      default:
        return drop(i, "sent an unexpected " + wire::type_name(h.type) + " message", true);
    }
  }

  void merge_members(int i, net::Message& m) {
    if (m.frames.size() != 1) return drop(i, "sent a member list without its frame", true);
    std::vector<wire::Member> list;
    try {
      list = wire::decode_members(m.frame(0));
    } catch (const nytr::Error& e) {
      return drop(i, std::string("sent a malformed member list: ") + e.what(), true);
    }
    if (list.empty()) return drop(i, "sent an empty member list", true);
    members_heard_ = true;
    // The first entry is the node itself: learn the address it is known by in the cluster.
    if (nodes_[i].address != list[0].address) {
      bool known = false;
      for (const auto& s : nodes_) known |= s.address == list[0].address;
      if (!known) nodes_[i].address = list[0].address;
    }
    nodes_[i].threads = std::max<uint32_t>(1, list[0].threads);
    nodes_[i].speed = list[0].speed;
    predictor_.set_speed(i, list[0].speed);
    for (size_t k = 1; k < list.size(); ++k) {
      const wire::Member& e = list[k];
      if (e.age > 1.0) continue;
      int found = -1;
      for (size_t j = 0; j < nodes_.size(); ++j)
        if (nodes_[j].address == e.address) found = int(j);
      if (found < 0) {
        if (!keys_.enabled() && !net::is_loopback(e.address)) continue;
        int j = add_node(e.address);
        nodes_[j].threads = std::max<uint32_t>(1, e.threads);
        nodes_[j].speed = e.speed;
        predictor_.set_speed(j, e.speed);
        ping(nodes_[j]);
        nytr::log::debug("polatsk: member " + e.address + " learned from " + nodes_[i].address);
      } else if (!nodes_[found].banned && !nodes_[found].sock) {
        // Dropped for silence, alive again by the cluster's heartbeats: reconnect.
        if (net::seconds_since(dead_since_[found]) > kDeadAfter) {
          connect(nodes_[found]);
          ping(nodes_[found]);
        }
      }
    }
  }

  void serve_blob(int i, const Header& h) {
    BlobId id{h.a};
    nodes_[i].fetched.insert(h.a);
    Header c{Type::blob_chunk};
    c.a = h.a;
    c.b = h.b;
    if (!blobs_->contains(id)) {
      c.c = 1;
      counters_.bytes_out += send_to(nodes_[i], c);
      return;
    }
    BlobStore::BytesPtr bytes = blobs_->get(id);
    uint64_t total = bytes->size();
    if (h.b > total) {
      c.c = 1;
      counters_.bytes_out += send_to(nodes_[i], c);
      return;
    }
    size_t n = std::min<uint64_t>(wire::kBlobChunk, total - h.b);
    uint8_t tot[8];
    std::memcpy(tot, &total, 8);
    std::span<const uint8_t> frames[] = {std::span<const uint8_t>(tot, 8),
                                         std::span<const uint8_t>(bytes->data() + h.b, n)};
    counters_.bytes_out += send_to(nodes_[i], c, frames);
  }

  void on_remote_result(int i, net::Message& m) {
    const Header& h = m.header;
    if (!running_ || h.a != batch_) {
      ++counters_.late;  // a result of an earlier batch
      learn_late_cold_start(i, h);
      return;
    }
    NodeState& s = nodes_[i];
    TaskId t = h.b;
    if (t >= state_.size() || !s.given.count(t))
      return drop(i, "sent a result for task " + std::to_string(t) + ", which it was not given", true);
    s.given.erase(t);
    --s.inflight;
    slot_freed_ = true;
    TaskState& ts = state_[t];
    std::optional<Holder> held;
    for (const Holder& x : ts.holders)
      if (x.node == i) held = x;
    std::erase_if(ts.holders, [i](const Holder& x) { return x.node == i; });
    if (h.type == Type::failure) {
      std::string msg = m.frames.empty() ? std::string() : m.frames[0].to_string();
      if (h.flags == 1) return drop(i, msg, false);  // the node's fault: re-issue elsewhere
      if (h.flags == 2) {                            // abandoned on cancel
        if (!ts.done && ts.holders.empty()) pending_.push_front(t);
        return;
      }
      // A task error is deterministic: run the task here; failing here too, it is the task's error
      // (and that is the one reported), succeeding, the node is at fault.
      if (!local_work_) {
        if (!ts.done && !error_) {
          int code = int(h.c);
          error_ = std::make_exception_ptr(nytr::Error(nytr::ExitCode(code >= 1 && code <= 4 ? code : 1), msg));
        }
        return;
      }
      if (!ts.done && ts.failed_on < 0) {
        ts.failed_on = i;
        ts.failure = msg;
        nytr::log::debug("polatsk: task " + std::to_string(t) + " failed on " + s.address + " (" + msg +
                         "); running it here");
        local_pending_.push_back(t);
      }
      return;
    }
    if (m.frames.size() != 1) return drop(i, "sent a result without its frame", true);
    const std::string& name = (*tasks_)[t].name;
    if (held && held->cold) predictor_.observe_cold(i, name, net::seconds_since(held->start) - double(h.c) * 1e-6);
    s.warm = true;
    if (ts.done) {
      ++counters_.duplicates;
      return;
    }
    predictor_.observe(i, name, (*tasks_)[t].cost, double(h.c) * 1e-6);
    auto bytes = m.frame(0);
    deliver(t, std::vector<uint8_t>(bytes.begin(), bytes.end()));
    ++s.results;
  }

  void drain_local() {
    wake_.clear();
    std::vector<LocalDone> done;
    {
      std::lock_guard lock(local_mutex_);
      done.swap(local_done_);
    }
    for (auto& d : done) {
      if (!running_ || d.batch != batch_) continue;  // a copy that outlived its batch
      NodeState& s = nodes_[0];
      s.given.erase(d.task);
      --s.inflight;
      slot_freed_ = true;
      TaskState& ts = state_[d.task];
      std::erase_if(ts.holders, [](const Holder& x) { return x.node == 0; });
      if (d.cancelled) {
        if (!ts.done && ts.holders.empty()) pending_.push_front(d.task);
        continue;
      }
      if (d.error) {
        if (!ts.done && !error_) error_ = d.error;
        continue;
      }
      if (ts.done) {
        ++counters_.duplicates;
        continue;
      }
      if (ts.failed_on > 0)
        drop(ts.failed_on, "task " + std::to_string(d.task) + " failed there (" + ts.failure + ") but not here", true);
      predictor_.observe(0, (*tasks_)[d.task].name, (*tasks_)[d.task].cost, d.seconds);
      deliver(d.task, std::move(d.bytes));
      ++s.results;
      ++counters_.local_results;
    }
  }

  void deliver(TaskId t, std::vector<uint8_t> bytes) {
    state_[t].done = true;
    ++done_;
    ++counters_.results;
    if (error_ || stop_) return;
    try {
      if (on_result_) on_result_(t, std::move(bytes));
      long permille = long(done_ * 1000 / state_.size());
      if (progress_ && (permille != last_permille_ || done_ == state_.size())) {
        last_permille_ = permille;
        if (!progress_(double(done_) / double(state_.size()), "tasks")) stop_ = true;
      }
    } catch (...) {
      error_ = std::current_exception();
    }
  }

  int credit(int i) const {
    const NodeState& s = nodes_[i];
    bool fine = grain_ == Grain::fine;
    if (i == 0) return int(s.threads) * (fine ? 4 : 1);
    return int(s.threads) * (fine ? kFineDepth : 1);
  }

  bool usable(int i) const {
    const NodeState& s = nodes_[i];
    return s.alive && !s.banned && (i == 0 || s.sock);
  }

  void assign(TaskId t, int i) {
    NodeState& s = nodes_[i];
    const Task& task = (*tasks_)[t];
    if (i == 0) {
      {
        std::lock_guard lock(local_mutex_);
        local_queue_.push_back({batch_, t, fns_[t], task.args, cancel_});
      }
      local_cv_.notify_one();
    } else {
      Header h{Type::task};
      h.a = batch_;
      h.b = t;
      h.c = uint32_t(state_[t].holders.size());
      std::span<const uint8_t> frames[] = {net::bytes_of(task.name), task.args.bytes()};
      size_t sent = s.sock ? send_to(s, h, frames) : 0;
      if (sent == 0) {
        // The node went away since it last spoke (often between batches, when nobody reads its
        // socket). The task was taken off the queue to be sent: unless another copy runs, it goes
        // back, or the batch would wait for it forever.
        drop(i, "cannot take more messages (not connected)", false);
        if (!state_[t].done && state_[t].holders.empty()) {
          pending_.push_front(t);
          ++counters_.reissued;
        }
        return;
      }
      counters_.bytes_out += sent;
    }
    ++counters_.sent;
    s.given.insert(t);
    ++s.inflight;
    // Fine tasks queue by the hundred on a node: their wait there is not a cold start.
    bool cold = grain_ == Grain::coarse && i != 0 && !s.warm && s.needs_setup;
    state_[t].holders.push_back({i, Clock::now(), cold ? predictor_.cold(i, task.name) : 0.0, cold});
  }

  double predict(int i, TaskId t) const { return predictor_.predict(i, (*tasks_)[t].name, (*tasks_)[t].cost); }
  // The prediction for task t given to node i now: a node that has returned nothing of the batch
  // yet, with blobs here it has not fetched, first sets up what the batch's tasks share there.
  double predict_start(int i, TaskId t) const {
    double p = predict(i, t);
    const NodeState& s = nodes_[size_t(i)];
    if (p >= 0 && i != 0 && !s.warm && s.needs_setup) p += predictor_.cold(i, (*tasks_)[t].name);
    return p;
  }
  // The prediction a running copy was given, its cold start included.
  double predict_held(const Holder& h, TaskId t) const {
    double p = predict(h.node, t);
    return p >= 0 ? p + h.extra : p;
  }

  void dispatch() {
    while (!local_pending_.empty() && nodes_[0].inflight < credit(0) && !stop_ && !error_) {
      TaskId t = local_pending_.front();
      local_pending_.pop_front();
      if (!state_[t].done) assign(t, 0);
    }
    std::vector<placement::FineCandidate> fine;
    bool fine_ready = false;
    while (!pending_.empty() && !stop_ && !error_) {
      TaskId t = pending_.front();
      if (state_[t].done) {
        pending_.pop_front();
        continue;
      }
      int pick = -1;
      if (grain_ == Grain::fine) {
        // Weights are figured once per pass (a pass places thousands of tiny tasks); a node leaves the
        // draw when its pipeline is full.
        if (!fine_ready) {
          fine.clear();
          for (size_t i = 0; i < nodes_.size(); ++i) {
            if (!usable(int(i)) || nodes_[i].inflight >= credit(int(i))) continue;
            double p = predict(int(i), t);
            fine.push_back(
                {int(i), p > 0 ? nodes_[i].threads / p : nodes_[i].threads * std::max(nodes_[i].speed, 1e-3)});
          }
          fine_ready = true;
        }
        pick = placement::pick_fine(fine, rng_);
        if (pick >= 0 && nodes_[size_t(pick)].inflight + 1 >= credit(pick))
          std::erase_if(fine, [pick](const placement::FineCandidate& c) { return c.node == pick; });
      } else {
        std::vector<placement::CoarseCandidate> c;
        for (size_t i = 0; i < nodes_.size(); ++i) {
          if (!usable(int(i))) continue;
          const NodeState& s = nodes_[i];
          double p = predict_start(int(i), t);
          int free_slots = int(s.threads) - s.inflight;
          double free_in = 0;
          if (free_slots <= 0) {
            free_in = 1e30;
            for (TaskId g : s.given)
              for (const Holder& h : state_[g].holders)
                if (h.node == int(i)) {
                  double q = predict_held(h, g);
                  free_in = std::min(free_in, q >= 0 ? placement::time_left(q, net::seconds_since(h.start)) : 0.0);
                }
            if (free_in > 1e29) free_in = 0;
          }
          c.push_back({int(i), std::max(free_slots, 0), int(s.threads), free_in, p});
        }
        pick = placement::pick_coarse(c, pending_.size());
      }
      if (pick < 0) break;
      pending_.pop_front();
      assign(t, pick);
      // A send that failed dropped the node (and put the task back): it leaves the fine draw.
      if (!usable(pick)) std::erase_if(fine, [pick](const placement::FineCandidate& c) { return c.node == pick; });
    }
  }

  void speculate() {
    if (!pending_.empty() || stop_ || error_ || done_ == state_.size()) return;
    for (size_t i = 0; i < nodes_.size(); ++i) {
      if (!usable(int(i)) || nodes_[i].inflight >= int(nodes_[i].threads)) continue;
      std::vector<placement::RunningCopy> running;
      for (size_t j = 0; j < nodes_.size(); ++j) {
        if (j == i) continue;
        for (TaskId t : nodes_[j].given) {
          const TaskState& ts = state_[t];
          if (ts.done) continue;
          bool here = false;
          for (const Holder& h : ts.holders) here |= h.node == int(i);
          if (here) continue;
          for (const Holder& h : ts.holders)
            if (h.node == int(j))
              running.push_back({t, int(j), net::seconds_since(h.start), predict_held(h, t), int(ts.holders.size())});
        }
      }
      if (running.empty()) continue;
      int k = placement::pick_speculative(running, predict_start(int(i), running.front().task));
      if (k < 0) continue;
      TaskId t = running[size_t(k)].task;
      nytr::log::debug("polatsk: speculative copy of task " + std::to_string(t) + " on " + nodes_[i].address +
                       " (running " + std::to_string(fmt_ms(running[size_t(k)].elapsed)).substr(0, 6) + " ms on " +
                       nodes_[running[size_t(k)].node].address + ")");
      ++counters_.speculative;
      assign(t, int(i));
    }
  }

  // A node's first task of the batch that is still out when the batch ends has taken at least this
  // long beyond its run time: a lower bound, learned as the figure (else a node whose first tasks
  // always lose the race would never be learned from, and its halving figure would keep inviting
  // more). Results of the batch that come later are dropped unread.
  // Such a task's result, if it comes while a later batch runs (a cold start is mostly building,
  // which does not stop on the cancel), gives the whole figure.
  void learn_unfinished_cold_starts() {
    unfinished_cold_.clear();
    for (size_t i = 1; i < nodes_.size(); ++i)
      for (TaskId t : nodes_[i].given)
        for (const Holder& h : state_[t].holders) {
          double p = predict(int(i), t);
          if (h.node != int(i) || !h.cold || p < 0) continue;
          predictor_.observe_cold(int(i), (*tasks_)[t].name, net::seconds_since(h.start) - p);
          unfinished_cold_[{int(i), batch_, t}] = {h.start, (*tasks_)[t].name};
        }
  }
  void learn_late_cold_start(int i, const Header& h) {
    auto it = unfinished_cold_.find({i, h.a, h.b});
    if (it == unfinished_cold_.end()) return;
    if (h.type == Type::result)
      predictor_.observe_cold(i, it->second.name, net::seconds_since(it->second.start) - double(h.c) * 1e-6);
    unfinished_cold_.erase(it);
  }

  void housekeeping() {
    auto now = Clock::now();
    for (size_t i = 1; i < nodes_.size(); ++i) {
      NodeState& s = nodes_[i];
      if (s.banned || !s.sock) continue;
      if (std::chrono::duration<double>(now - s.pinged).count() > kPingEvery) ping(s);
      double silent = std::chrono::duration<double>(now - s.heard).count();
      if (s.alive && silent > kDeadAfter)
        drop(int(i), "no answer for " + std::to_string(silent).substr(0, 4) + " s", false);
      else if (!s.alive && silent > 4 * kDeadAfter) {
        s.sock.reset();  // never answered: stop trying until the cluster reports it again
        dead_since_[int(i)] = now;
      }
    }
    if (std::chrono::duration<double>(now - members_asked_).count() > kMembersEvery) {
      members_asked_ = now;
      std::vector<int> alive;
      for (size_t i = 1; i < nodes_.size(); ++i)
        if (usable(int(i))) alive.push_back(int(i));
      if (!alive.empty()) ask_members(nodes_[size_t(alive[rng_() % alive.size()])]);
    }
  }

  void work(int index, int threads) {
    for (;;) {
      LocalJob j;
      {
        std::unique_lock lock(local_mutex_);
        local_cv_.wait(lock, [&] { return closing_ || !local_queue_.empty(); });
        if (closing_) return;
        j = std::move(local_queue_.front());
        local_queue_.pop_front();
        ++local_running_;
      }
      LocalDone d{j.batch, j.task, {}, 0, nullptr, false};
      auto start = Clock::now();
      SetupScope::take_thread_seconds();
      try {
        if (j.cancel->load()) throw Cancelled();
        TaskContext ctx(j.task, index, threads, *blobs_, *j.cancel);
        d.bytes = (*j.fn)(ctx, j.args);
      } catch (const Cancelled&) {
        d.cancelled = true;
      } catch (...) {
        d.error = std::current_exception();
      }
      d.seconds =
          std::max(0.0, net::seconds_since(start) - SetupScope::take_thread_seconds());  // what placement learns
      bool first;
      {
        std::lock_guard lock(local_mutex_);
        first = local_done_.empty();  // the scheduler takes them all at once: one wake-up is enough
        local_done_.push_back(std::move(d));
        --local_running_;
      }
      if (first) wake_.notify();
    }
  }

  void shutdown() {
    {
      std::lock_guard lock(local_mutex_);
      closing_ = true;
      for (auto& j : local_queue_) j.cancel->store(true);
      local_queue_.clear();
    }
    local_cv_.notify_all();
    for (auto& t : workers_)
      if (t.joinable()) t.join();
    workers_.clear();
    // The last batch's cancels may still be queued: give them a moment to leave, so the nodes free
    // the threads that ran or waited for this process's tasks now rather than when they notice its
    // silence (the context's end waits at most this long for a node that does not take them).
    for (auto& s : nodes_)
      if (s.sock) s.sock->set(zmq::sockopt::linger, kCloseLinger);
  }

  // A batch is over when run() returns (as a Ray get() or a Dask gather): no copy of its tasks still
  // runs on this process's threads, where it may read the caller's state (a speculative copy of a
  // straggler, or the original of a task a node's copy finished first). Queued copies are dropped,
  // running ones see the cancel flag (tasks that poll it stop at once), the others are waited for.
  // The sockets are served meanwhile: pongs keep the nodes alive through a long wait, and results of
  // this batch that arrive now are counted as duplicates.
  void wait_local_copies() {
    auto start = Clock::now();
    int waited = 0;
    for (;;) {
      {
        std::lock_guard lock(local_mutex_);
        std::erase_if(local_queue_, [&](const LocalJob& j) { return j.batch == batch_; });
        if (local_running_ == 0) break;
        waited = std::max(waited, local_running_);
      }
      housekeeping();
      poll(5);
    }
    drain_local();
    counters_.local_wait = net::seconds_since(start);
    counters_.local_waited = uint64_t(waited);
  }

  void log_batch(size_t n, double seconds);

  std::string seed_;
  net::Keys keys_;
  std::shared_ptr<BlobStore> blobs_;
  std::mt19937_64 rng_;
  zmq::context_t ctx_;
  net::Wakeup wake_;                       // a local task finished
  std::vector<NodeState> nodes_;           // [0] = this process
  std::vector<net::WaitItem> wait_items_;  // poll()'s, kept to spare an allocation per wait
  std::vector<int> wait_which_;
  std::map<int, Clock::time_point> dead_since_;
  placement::Predictor predictor_;
  struct UnfinishedCold {
    Clock::time_point start;
    std::string name;
  };
  std::map<std::tuple<int, uint64_t, TaskId>, UnfinishedCold> unfinished_cold_;  // of the last batch
  bool slot_freed_ = false;  // a slot freed since speculation was last looked at
  uint64_t ping_seq_ = 0;
  Clock::time_point members_asked_{};
  Clock::time_point listened_{};  // the last time poll() read the sockets
  bool members_heard_ = false;
  bool local_work_ = true;
  ClusterCounters counters_;

  // The batch being run.
  bool running_ = false, stop_ = false;
  uint64_t batch_ = 0;
  const std::vector<Task>* tasks_ = nullptr;
  std::vector<const TaskFn*> fns_;
  Grain grain_ = Grain::fine;
  std::vector<TaskState> state_;
  std::deque<TaskId> pending_, local_pending_;
  size_t done_ = 0;
  long last_permille_ = 0;
  std::exception_ptr error_;
  ResultFn on_result_;
  nytr::ProgressFn progress_;
  std::shared_ptr<std::atomic<bool>> cancel_;

  // Local threads.
  std::mutex local_mutex_;
  std::condition_variable local_cv_;
  std::deque<LocalJob> local_queue_;
  std::vector<LocalDone> local_done_;
  int local_running_ = 0;
  bool closing_ = false;
  std::vector<std::thread> workers_;
};

RunStatus ClusterPool::run(std::vector<Task> tasks, ResultFn on_result, nytr::ProgressFn progress) {
  const size_t n = tasks.size();
  // Resolve every name first (the same error as the local backend for a typo).
  fns_.assign(n, nullptr);
  grain_ = Grain::fine;
  for (size_t i = 0; i < n; ++i) {
    fns_[i] = (i > 0 && tasks[i].name == tasks[i - 1].name) ? fns_[i - 1] : &find_task(tasks[i].name);
    if (i == 0 || tasks[i].name != tasks[i - 1].name)
      if (task_grain(tasks[i].name) == Grain::coarse) grain_ = Grain::coarse;
  }
  if (progress && !progress(0.0, "tasks") && n > 0) return RunStatus::cancelled;
  if (n == 0) return RunStatus::completed;
  if (interrupt_requested()) return RunStatus::cancelled;

  auto start = Clock::now();
  ++batch_;
  tasks_ = &tasks;
  state_.assign(n, TaskState{});
  pending_.clear();
  local_pending_.clear();
  for (TaskId t = 0; t < n; ++t) pending_.push_back(t);
  done_ = 0;
  last_permille_ = 0;
  error_ = nullptr;
  stop_ = false;
  on_result_ = std::move(on_result);
  progress_ = std::move(progress);
  cancel_ = std::make_shared<std::atomic<bool>>(false);
  counters_ = {};
  for (auto& s : nodes_) {
    s.given.clear();
    s.inflight = 0;
    s.results = 0;
    s.warm = false;
  }
  // A node that has fetched every blob this process holds has nothing to set up for the batch (its
  // tasks find what they build cached): a cold start is expected only where new blobs wait, such
  // as the state of each pass of a preparation.
  std::vector<BlobId> held = blobs_->ids();
  for (size_t i = 1; i < nodes_.size(); ++i)
    nodes_[i].needs_setup =
        std::any_of(held.begin(), held.end(), [&](BlobId b) { return !nodes_[i].fetched.count(b.hash); });
  std::vector<std::string> names;  // the batch's task names (nearly always one)
  for (const Task& task : *tasks_)
    if (std::find(names.begin(), names.end(), task.name) == names.end()) names.push_back(task.name);
  predictor_.new_batch(names);
  running_ = true;
  // Between batches nobody reads the sockets (nor pings), so a node's silence since then says nothing:
  // it is counted from now, and a ping asks each node to speak (a dead one is dropped 2 s into the batch).
  if (net::seconds_since(listened_) > kPingEvery)
    for (size_t i = 1; i < nodes_.size(); ++i)
      if (nodes_[i].sock && !nodes_[i].banned && nodes_[i].alive) {
        nodes_[i].heard = Clock::now();
        ping(nodes_[i]);
      }

  auto last_spec = Clock::now();
  auto some_node = Clock::now();  // last seen with a node to run tasks on
  while (done_ < n && !stop_ && !error_) {
    if (interrupt_requested()) {
      stop_ = true;
      break;
    }
    housekeeping();
    // Without local work nothing runs while every node is gone: after kNoNodeTimeout the batch
    // fails rather than wait for a node that may never come back.
    if (!local_work_) {
      bool any = false;
      for (size_t i = 1; i < nodes_.size(); ++i) any = any || usable(int(i));
      if (any) {
        some_node = Clock::now();
      } else if (net::seconds_since(some_node) > kNoNodeTimeout) {
        error_ = std::make_exception_ptr(nytr::RuntimeError(
            "polatsk: no node of the cluster " + seed_ + " has been usable for " + std::to_string(int(kNoNodeTimeout)) +
            " s; " + std::to_string(n - done_) + " of the batch's " + std::to_string(n) +
            " tasks did not run (this process runs none itself)"));
        break;
      }
    }
    dispatch();
    // Speculation is looked at every 5 ms, and in a coarse batch at once when a slot frees with
    // nothing left to give out (this process's thread would otherwise idle until the next look).
    // A fine batch's nodes hold hundreds of queued tasks each, which would all look overdue to a
    // look at every freed slot: there the pace stays, and the nodes' queues drain on their own.
    if ((slot_freed_ && grain_ == Grain::coarse) || net::seconds_since(last_spec) > 0.005) {
      slot_freed_ = false;
      speculate();
      last_spec = Clock::now();
    }
    // Results and local completions wake the wait at once; the timeout only paces speculation and
    // the re-look at tasks held back for a faster node (a slot that frees wakes it too).
    poll(5);
  }

  // Stop every copy still out: nodes drop the batch's queued tasks, local copies see the flag. A node
  // that returned everything it was given over its current connection holds nothing of the batch
  // (tasks sent over an earlier connection were released when it was dropped, and a node's cancel
  // only reaches tasks of the connection it arrives on), so it gets no cancel: on the single-call
  // path that is one message fewer per call for the node to receive and handle.
  cancel_->store(true);
  learn_unfinished_cold_starts();
  for (size_t i = 1; i < nodes_.size(); ++i)
    if (nodes_[i].sock && !nodes_[i].banned && !nodes_[i].given.empty()) {
      Header c{Type::cancel};
      c.a = batch_;
      counters_.bytes_out += send_to(nodes_[i], c);
    }
  wait_local_copies();
  running_ = false;
  log_batch(n, net::seconds_since(start));
  tasks_ = nullptr;
  on_result_ = nullptr;
  progress_ = nullptr;
  if (error_) std::rethrow_exception(error_);
  return done_ == n ? RunStatus::completed : RunStatus::cancelled;
}

void ClusterPool::log_batch(size_t n, double seconds) {
  if (nytr::log::level() < nytr::log::Level::verbose) return;
  const ClusterCounters& c = counters_;
  std::string policy =
      grain_ == Grain::fine ? "fine: performance-weighted random node" : "coarse: earliest predicted completion";
  nytr::log::debug("polatsk: batch of " + std::to_string(n) + " tasks (" + policy + ") in " +
                   std::to_string(seconds).substr(0, 6) + " s; reissued " + std::to_string(c.reissued) +
                   ", speculative " + std::to_string(c.speculative) + ", duplicates dropped " +
                   std::to_string(c.duplicates) + ", late dropped " + std::to_string(c.late) + ", nodes dropped " +
                   std::to_string(c.dropped_nodes) + ", " + std::to_string(c.bytes_out) + " B out, " +
                   std::to_string(c.bytes_in) + " B in" +
                   (c.local_waited ? "; waited " + std::to_string(fmt_ms(c.local_wait)).substr(0, 6) + " ms for " +
                                         std::to_string(c.local_waited) + " local copies to end"
                                   : ""));
  const std::string& name = n > 0 && tasks_ ? (*tasks_)[0].name : std::string();
  for (size_t i = 0; i < nodes_.size(); ++i) {
    const NodeState& s = nodes_[i];
    double p = predictor_.predict(int(i), name, 0);
    double cold = predictor_.cold(int(i), name);
    nytr::log::debug("polatsk:   " + s.address +
                     (s.banned  ? " (banned)"
                      : s.alive ? ""
                                : " (gone)") +
                     ": " + std::to_string(s.results) + " results, " + std::to_string(s.threads) + " threads, speed " +
                     std::to_string(s.speed).substr(0, 6) +
                     (p >= 0 ? ", learned " + std::to_string(p * 1e3).substr(0, 7) + " ms per unit of " + name : "") +
                     (cold > 0 ? ", cold start " + std::to_string(cold * 1e3).substr(0, 6) + " ms" : ""));
  }
}

}  // namespace

std::unique_ptr<Pool> make_cluster_pool(const PoolOptions& options) { return std::make_unique<ClusterPool>(options); }

}  // namespace polatsk
