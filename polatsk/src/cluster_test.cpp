// Unit tests of the cluster backend's parts that need no second process: the wire header, the
// member list, endpoints, keys and the placement policies. The multi-process tests are in
// tests/cluster.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <mutex>
#include <optional>
#include <random>
#include <thread>

#include "core/error.h"
#include "core/log.h"
#include "placement.h"
#include "polatsk/builtin.h"
#include "polatsk/node.h"
#include "polatsk/pool.h"
#include "protocol.h"
#include "transport.h"

namespace polatsk {
namespace {

TEST(Wire, HeaderRoundTripsEveryField) {
  wire::Header h{wire::Type::result, 3, 0x0102030405060708ull, 42, 77, 9};
  auto bytes = wire::encode(h);
  ASSERT_EQ(bytes.size(), wire::kHeaderBytes);
  EXPECT_LE(bytes.size(), 64u);
  wire::Decoded d = wire::decode(bytes, 9);
  ASSERT_TRUE(d.header) << d.error;
  EXPECT_EQ(d.header->type, wire::Type::result);
  EXPECT_EQ(d.header->flags, 3);
  EXPECT_EQ(d.header->a, 0x0102030405060708ull);
  EXPECT_EQ(d.header->b, 42u);
  EXPECT_EQ(d.header->c, 77u);
}

TEST(Wire, RefusesBadMagicVersionTypeAndSize) {
  wire::Header h{wire::Type::task};
  h.payload = 5;
  auto good = wire::encode(h);
  EXPECT_TRUE(wire::decode(good, 5).header);
  EXPECT_NE(wire::decode(good, 4).error.find("payload"), std::string::npos);  // frames do not add up

  auto bad = good;
  bad[0] ^= 0xff;
  EXPECT_NE(wire::decode(bad, 5).error.find("magic"), std::string::npos);
  bad = good;
  bad[4] = 0;  // version 0: an old peer
  EXPECT_NE(wire::decode(bad, 5).error.find("protocol version 0"), std::string::npos);
  bad = good;
  bad[6] = 200;
  EXPECT_NE(wire::decode(bad, 5).error.find("message type 200"), std::string::npos);
  bad = good;
  bad[6] = 0;
  EXPECT_FALSE(wire::decode(bad, 5).header);
  std::vector<uint8_t> shorter(good.begin(), good.end() - 1);
  EXPECT_NE(wire::decode(shorter, 5).error.find("31 bytes"), std::string::npos);
  std::mt19937 rng(1);
  for (int i = 0; i < 2000; ++i) {  // random bytes never pass as a header
    std::vector<uint8_t> junk(wire::kHeaderBytes);
    for (auto& b : junk) b = uint8_t(rng());
    EXPECT_FALSE(wire::decode(junk, 0).header);
  }
}

TEST(Wire, MemberListRoundTripsAndRejectsTruncation) {
  std::vector<wire::Member> in = {{"tcp://127.0.0.1:7001", 5, 2, 120.5f, 3, 99, 0.25},
                                  {"tcp://10.0.0.2:7002", 1, 16, 80.f, 0, 0, 1.5}};
  auto bytes = wire::encode_members(in);
  auto out = wire::decode_members(bytes);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].address, "tcp://127.0.0.1:7001");
  EXPECT_EQ(out[0].heartbeat, 5u);
  EXPECT_EQ(out[1].threads, 16u);
  EXPECT_FLOAT_EQ(out[0].speed, 120.5f);
  EXPECT_EQ(out[0].done, 99u);
  EXPECT_DOUBLE_EQ(out[1].age, 1.5);
  for (size_t cut = 0; cut < bytes.size(); ++cut) {
    std::vector<uint8_t> part(bytes.begin(), bytes.begin() + long(cut));
    EXPECT_THROW(wire::decode_members(part), nytr::RuntimeError) << cut;
  }
  bytes.push_back(0);
  EXPECT_THROW(wire::decode_members(bytes), nytr::RuntimeError);
  std::vector<wire::Member> notcp = {{"udp://x:1", 1, 1, 1, 0, 0, 0}};
  EXPECT_THROW(wire::decode_members(wire::encode_members(notcp)), nytr::RuntimeError);
}

TEST(Endpoint, ParsesAndRefuses) {
  EXPECT_EQ(net::endpoint("127.0.0.1:7000", "--cluster"), "tcp://127.0.0.1:7000");
  EXPECT_EQ(net::endpoint("tcp://host-a:80", "--cluster"), "tcp://host-a:80");
  EXPECT_THROW(net::endpoint("host", "--cluster"), nytr::UsageError);
  EXPECT_THROW(net::endpoint("host:0", "--cluster"), nytr::UsageError);
  EXPECT_THROW(net::endpoint("host:70000", "--cluster"), nytr::UsageError);
  EXPECT_THROW(net::endpoint("ho;st:7", "--cluster"), nytr::UsageError);
  EXPECT_TRUE(net::is_loopback("tcp://127.0.0.1:7"));
  EXPECT_TRUE(net::is_loopback("tcp://localhost:7"));
  EXPECT_FALSE(net::is_loopback("tcp://10.1.2.3:7"));
}

TEST(Pool, ClusterWithoutKeysIsLoopbackOnly) {
  EXPECT_THROW(make_pool({.cluster = "10.1.2.3:7000"}), nytr::UsageError);
  NodeOptions o;
  o.listen = "10.1.2.3:7000";
  EXPECT_THROW(run_node(o), nytr::UsageError);
  o.listen = "0.0.0.0:7000";
  EXPECT_THROW(run_node(o), nytr::UsageError);
}

TEST(Pool, ClusterThatDoesNotAnswerIsAClearError) {
  // Nothing listens on this port: the pool says so instead of hanging.
  try {
    (void)make_pool({.cluster = "127.0.0.1:9"});
    FAIL() << "no error";
  } catch (const nytr::RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("no answer from tcp://127.0.0.1:9"), std::string::npos) << e.what();
  }
}

TEST(Keys, MadeKeysLoadAndAreNotOverwritten) {
  auto dir = std::filesystem::temp_directory_path() / ("polatsk_keys_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  make_cluster_keys(dir.string());
  net::Keys k = net::load_keys(dir.string());
  EXPECT_EQ(k.server_public.size(), 40u);
  EXPECT_EQ(k.authorized.count(k.member_public), 1u);
  EXPECT_NE(k.server_public, k.member_public);
  EXPECT_THROW(make_cluster_keys(dir.string()), nytr::OutputError);
  std::filesystem::remove(dir / "member.secret");
  EXPECT_THROW(net::load_keys(dir.string()), nytr::InputError);
  std::filesystem::remove_all(dir);
}

TEST(Placement, FineIsWeightedByThroughput) {
  std::mt19937_64 rng(7);
  std::vector<placement::FineCandidate> c = {{0, 1.0}, {1, 3.0}, {2, 0.0}};
  int counts[3] = {0, 0, 0};
  for (int i = 0; i < 40000; ++i) ++counts[placement::pick_fine(c, rng)];
  EXPECT_EQ(counts[2], 0);
  EXPECT_NEAR(counts[1] / double(counts[0]), 3.0, 0.15);
  EXPECT_EQ(placement::pick_fine({}, rng), -1);
  std::vector<placement::FineCandidate> zero = {{4, 0.0}, {5, 0.0}};
  int z = placement::pick_fine(zero, rng);
  EXPECT_TRUE(z == 4 || z == 5);
}

TEST(Placement, PredictorLearnsPerNodeAndName) {
  placement::Predictor p(0.5);
  EXPECT_LT(p.predict(1, "tile", 100), 0);
  p.observe(1, "tile", 100, 1.0);  // 10 ms per unit
  EXPECT_NEAR(p.predict(1, "tile", 200), 2.0, 1e-9);
  p.observe(1, "tile", 100, 3.0);  // mean moves half way: 20 ms per unit
  EXPECT_NEAR(p.predict(1, "tile", 100), 2.0, 1e-9);
  EXPECT_LT(p.predict(1, "other", 1), 0);
  // Node 2 has no history: borrowed from node 1, scaled by calibrated speed (twice as fast -> half).
  p.set_speed(1, 10);
  p.set_speed(2, 20);
  EXPECT_NEAR(p.predict(2, "tile", 100), 1.0, 1e-9);
  p.forget(1);
  EXPECT_LT(p.predict(2, "tile", 100), 0);
}

// A cold start is 0 until seen; within a batch the largest first task counts; new_batch() folds it
// in by the smoothing, and a batch without one shrinks it by a quarter (so the node is tried again).
TEST(Placement, ColdStartIsLearnedPerBatchAndFadesUnseen) {
  placement::Predictor p(0.5);
  const std::vector<std::string> t = {"t"}, u = {"u"};
  p.new_batch(t);
  EXPECT_EQ(p.cold(1, "t"), 0.0);
  p.observe_cold(1, "t", 0.040);
  p.observe_cold(1, "t", 0.100);  // a second thread's first task waited longer
  p.observe_cold(1, "t", 0.060);
  EXPECT_DOUBLE_EQ(p.cold(1, "t"), 0.100);
  p.new_batch(t);
  EXPECT_DOUBLE_EQ(p.cold(1, "t"), 0.100);
  p.observe_cold(1, "t", 0.020);
  p.new_batch(t);
  EXPECT_DOUBLE_EQ(p.cold(1, "t"), 0.060);  // (0.100 + 0.020) / 2
  p.new_batch(t);                           // a batch of "t" that did not renew it
  EXPECT_DOUBLE_EQ(p.cold(1, "t"), 0.045);
  p.observe_cold(1, "t", -0.010);  // a result faster than its reported run: no negative figure
  p.new_batch(u);
  EXPECT_DOUBLE_EQ(p.cold(1, "t"), 0.0225);
  p.new_batch(t);  // the batch of "u" could not renew "t": no shrinking
  EXPECT_DOUBLE_EQ(p.cold(1, "t"), 0.0225);
  p.new_batch(t);
  EXPECT_DOUBLE_EQ(p.cold(1, "t"), 0.016875);
  EXPECT_EQ(p.cold(2, "t"), 0.0);
  EXPECT_EQ(p.cold(1, "u"), 0.0);
  p.forget(1);
  EXPECT_EQ(p.cold(1, "t"), 0.0);
}

TEST(Placement, CoarseWaitsForAFastNodeNearTheEnd) {
  // Node 0: 4 slots, 1 s per task, all busy, one frees in 0.2 s. Node 1: free, 4 s per task.
  std::vector<placement::CoarseCandidate> c = {{0, 0, 4, 0.2, 1.0}, {1, 1, 1, 0.0, 4.0}};
  EXPECT_EQ(placement::pick_coarse(c, 1), -1);  // last task: node 0 finishes it at 1.2 s, not 4 s
  EXPECT_EQ(placement::pick_coarse(c, 40), 1);  // 40 waiting: node 0 needs ~10 s for them, help
  c[1].predicted = -1;                          // never measured there: learn it
  EXPECT_EQ(placement::pick_coarse(c, 1), 1);
  std::vector<placement::CoarseCandidate> both_free = {{0, 2, 2, 0, 3.0}, {1, 1, 1, 0, 1.0}};
  EXPECT_EQ(placement::pick_coarse(both_free, 5), 1);  // shortest predicted run
  std::vector<placement::CoarseCandidate> none_free = {{0, 0, 2, 0.5, 1.0}};
  EXPECT_EQ(placement::pick_coarse(none_free, 5), -1);
}

TEST(Placement, AnOverdueSlotDoesNotLookAboutToFree) {
  EXPECT_DOUBLE_EQ(placement::time_left(1.0, 0.25), 0.75);
  // At its predicted end a task is not sure to end at once: a quarter of its prediction, at least.
  EXPECT_DOUBLE_EQ(placement::time_left(1.0, 1.0), 0.25);
  EXPECT_DOUBLE_EQ(placement::time_left(1.0, 0.9), 0.25);
  EXPECT_DOUBLE_EQ(placement::time_left(1.0, 1.5), 0.5);
  EXPECT_DOUBLE_EQ(placement::time_left(1.0, 3.0), 2.0);  // overran by 2 s: expect 2 s more
  // Node 0 predicted 15 ms a task, but its only slot has run one for 100 ms; node 1 is free at 20 ms
  // a task. The last task goes to node 1 rather than waiting for a slot that was due 85 ms ago.
  double left = placement::time_left(0.015, 0.100);
  std::vector<placement::CoarseCandidate> c = {{0, 0, 1, left, 0.015}, {1, 1, 1, 0.0, 0.020}};
  EXPECT_EQ(placement::pick_coarse(c, 1), 1);
  c[0].slot_free_in = 0.0;  // as if that slot were about to free: the task would wait for it
  EXPECT_EQ(placement::pick_coarse(c, 1), -1);
}

TEST(Placement, SpeculatesOnStragglersOnly) {
  std::vector<placement::RunningCopy> r = {
      {10, 1, 0.5, 1.0, 1},  // half done, 0.5 s left
      {11, 2, 0.1, 4.0, 1},  // slow node, 3.9 s left
  };
  EXPECT_EQ(placement::pick_speculative(r, 1.0), 1);   // a 1 s copy beats 3.9 s
  EXPECT_EQ(placement::pick_speculative(r, 5.0), -1);  // no copy would finish sooner
  r[1].copies = 2;
  EXPECT_EQ(placement::pick_speculative(r, 0.2), 0);  // task 11 already has two copies
  std::vector<placement::RunningCopy> stalled = {{12, 3, 5.0, 1.0, 1}};
  EXPECT_EQ(placement::pick_speculative(stalled, -1), 0);  // 5x over its prediction: copy it anyway
  // A node's first task of the name has no prediction: copied once it has run longer than a whole
  // copy here would take, not before, and not when this node's time is unknown too.
  // Past its prediction (0.35 s of a predicted 0.2 s): as long again left, so a 0.05 s copy is
  // taken and a 0.2 s one is not.
  std::vector<placement::RunningCopy> overdue = {{14, 5, 0.35, 0.2, 1}};
  EXPECT_EQ(placement::pick_speculative(overdue, 0.05), 0);
  EXPECT_EQ(placement::pick_speculative(overdue, 0.2), -1);
  std::vector<placement::RunningCopy> first = {{13, 4, 0.8, -1.0, 1}};
  EXPECT_EQ(placement::pick_speculative(first, 0.5), 0);
  EXPECT_EQ(placement::pick_speculative(first, 1.0), -1);
  EXPECT_EQ(placement::pick_speculative(first, -1), -1);
}

// --- A real node in a child process (fork), for what the pool does around its own threads. ---

// A free loopback port: bound to port 0 and released (another process may take it in between; the
// child then fails to listen and the pool reports no answer).
int free_port() {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  EXPECT_EQ(::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len), 0);
  ::close(fd);
  return ntohs(a.sin_port);
}

// "test.linger" runs `remote_ms` on a node and `local_ms` on the test's own process, where it also
// records how many copies started and ended: the result does not depend on where it ran.
struct LingerArgs {
  uint32_t local_ms = 0, remote_ms = 0;
  uint32_t polls_cancel = 0;  // 1: sleeps in 1 ms steps and stops when the batch is cancelled
  uint32_t value = 0;
};
bool g_in_client = false;  // false in the forked node
std::atomic<int> g_local_started{0}, g_local_ended{0};

std::vector<uint8_t> linger_task(TaskContext& ctx, const TaskArgs& args) {
  LingerArgs a = args.as<LingerArgs>();
  if (g_in_client) ++g_local_started;
  auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(g_in_client ? a.local_ms : a.remote_ms);
  while (std::chrono::steady_clock::now() < until) {
    if (a.polls_cancel && ctx.cancelled()) {
      if (g_in_client) ++g_local_ended;
      ctx.throw_if_cancelled();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(a.polls_cancel ? 1 : 5));
  }
  if (g_in_client) ++g_local_ended;
  return result_of(uint64_t(a.value) * 3 + 1);
}

// "test.fetch" asks for the blob its argument names, which its client (a bare socket in the test)
// never serves: the task holds a node thread until the fetch ends.
std::vector<uint8_t> fetch_task(TaskContext& ctx, const TaskArgs& args) {
  auto bytes = ctx.blobs().get(BlobId{args.as<uint64_t>()});
  return result_of(uint64_t(bytes->size()));
}

// "test.setup" sets up for 300 ms (in a SetupScope) the first time it runs in a node process, then
// runs 10 ms there; on the test's own process it runs 40 ms and counts its runs.
std::atomic<int> g_setup_local_runs{0};
std::vector<uint8_t> setup_task(TaskContext&, const TaskArgs& args) {
  static std::once_flag once;
  if (!g_in_client)
    std::call_once(once, [] {
      SetupScope setup;
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
    });
  if (g_in_client) ++g_setup_local_runs;
  std::this_thread::sleep_for(std::chrono::milliseconds(g_in_client ? 40 : 10));
  return result_of(args.as<uint32_t>() + 7);
}

class ForkedNode {
 public:
  explicit ForkedNode(int threads) {
    static const bool registered = register_task("test.linger", linger_task, Grain::coarse) &&
                                   register_task("test.fetch", fetch_task, Grain::coarse) &&
                                   register_task("test.setup", setup_task, Grain::coarse);
    (void)registered;
    address = "127.0.0.1:" + std::to_string(free_port());
    pid_ = ::fork();
    if (pid_ == 0) {
      g_in_client = false;
      nytr::log::set_level(nytr::log::Level::quiet);
      NodeOptions o;
      o.listen = address;
      o.threads = threads;
      int code = 3;
      try {
        code = run_node(o);
      } catch (...) {
      }
      ::_exit(code);
    }
    g_in_client = true;
  }
  ~ForkedNode() {
    g_in_client = false;
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
  }
  std::string address;

 private:
  pid_t pid_ = -1;
};

std::vector<Task> linger_batch(int n, LingerArgs a) {
  std::vector<Task> tasks;
  for (int i = 0; i < n; ++i) {
    a.value = uint32_t(i);
    tasks.push_back({"test.linger", TaskArgs::of(a)});
  }
  return tasks;
}

// Runs a batch of n linger tasks with the local start and end counts reset, and checks every
// task's result (its value times 3 plus 1).
RunStatus run_linger(Pool& pool, int n, LingerArgs a) {
  g_local_started = 0;
  g_local_ended = 0;
  std::vector<uint64_t> got(size_t(n), 0);
  RunStatus st =
      pool.run(linger_batch(n, a), [&](TaskId id, std::vector<uint8_t> r) { got[id] = result_as<uint64_t>(r); }, {});
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], i * 3 + 1) << i;
  return st;
}

// The pool's two local threads take the first two tasks (nothing is learned yet), which last 1.5 s
// here and 20 ms on the node: the node finishes the others, copies these two once they overran their
// prediction, and the batch is decided in a fraction of a second while the local copies
// sleep on. They ignore cancellation, so run() must wait for them: a batch is over when run()
// returns.
TEST(ClusterPool, RunReturnsOnlyWhenNoLocalCopyRuns) {
  ForkedNode node(2);
  auto pool = make_pool({.threads = 2, .cluster = node.address});
  auto t0 = std::chrono::steady_clock::now();
  RunStatus st = run_linger(*pool, 8, {1500, 20, 0, 0});
  const int started_at_end = g_local_started.load(), ended_at_end = g_local_ended.load();
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(st, RunStatus::completed);
  ASSERT_GE(started_at_end, 1) << "no task ran locally: the test shows nothing";
  EXPECT_EQ(ended_at_end, started_at_end) << "run() returned after " << seconds << " s while "
                                          << started_at_end - ended_at_end << " local copies still ran";
  EXPECT_GE(seconds, 1.4);

  // The next batch starts on a clean pool: every node still in use (no warning about silence).
  int warnings = nytr::log::warning_count();
  st = run_linger(*pool, 8, {20, 20, 0, 0});
  EXPECT_EQ(st, RunStatus::completed);
  EXPECT_EQ(g_local_ended.load(), g_local_started.load());
  EXPECT_EQ(nytr::log::warning_count(), warnings);
}

// The same with copies that poll the cancel flag: they stop when the batch is decided, so run()
// returns long before their 3 s are up, and still only after they ended.
TEST(ClusterPool, LocalCopiesThatPollCancellationStopAtOnce) {
  ForkedNode node(2);
  auto pool = make_pool({.threads = 2, .cluster = node.address});
  auto t0 = std::chrono::steady_clock::now();
  RunStatus st = run_linger(*pool, 8, {3000, 20, 1, 0});
  int started = g_local_started.load(), ended = g_local_ended.load();
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(st, RunStatus::completed);
  ASSERT_GE(started, 1);
  EXPECT_EQ(ended, started);
  EXPECT_LT(seconds, 2.5);
}

// Runs f on a thread of its own and returns its result, or fails the test and ends the process
// when it has not returned within 20 s (a pool's run() stuck waiting: there is nothing to join).
template <class F>
auto within_20_s(F f, const char* what) {
  auto done = std::async(std::launch::async, std::move(f));
  if (done.wait_for(std::chrono::seconds(20)) != std::future_status::ready) {
    ADD_FAILURE() << what << " did not end in 20 s";
    std::fflush(nullptr);
    std::_Exit(1);
  }
  return done.get();
}

// A node that dies between batches is found gone when the next batch's first task cannot be sent
// to it. That task goes back to the queue (it was lost, and the batch waited for it forever).
TEST(ClusterPool, ANodeGoneBetweenBatchesLosesNoTask) {
  auto node = std::make_unique<ForkedNode>(1);
  auto pool = make_pool({.threads = 1, .cluster = node->address});
  EXPECT_EQ(run_linger(*pool, 12, {100, 10, 1, 0}), RunStatus::completed);
  node.reset();  // SIGTERM, waited for: its connection closes
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(within_20_s(
                [&] {
                  return run_linger(*pool, 6, {10, 10, 1, 0});
                },
                "the batch after the node's death"),
            RunStatus::completed);
}

// The same for a fine batch, whose tasks are drawn among the nodes once per pass of the queue: the
// node dropped at the failed send leaves the draw (it was drawn again, and its reset socket used).
TEST(ClusterPool, ANodeGoneBetweenFineBatchesLosesNoTask) {
  register_builtin_tasks();
  auto node = std::make_unique<ForkedNode>(1);
  auto pool = make_pool({.threads = 1, .cluster = node->address});
  auto run_sin = [&](int n) {
    std::vector<Task> tasks;
    for (int i = 0; i < n; ++i) tasks.push_back({"polatsk.sin", TaskArgs::of(SinArgs{0.001 * i, 50})});
    std::vector<double> got(size_t(n), -1.0);
    RunStatus st = pool->run(tasks, [&](TaskId id, std::vector<uint8_t> r) { got[id] = result_as<double>(r); }, {});
    for (int i = 0; i < n; ++i) EXPECT_GE(got[size_t(i)], 0.0) << i;
    return st;
  };
  EXPECT_EQ(run_sin(2000), RunStatus::completed);
  node.reset();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(within_20_s([&] { return run_sin(2000); }, "the fine batch after the node's death"), RunStatus::completed);
}

// A pool that runs no task itself fails a batch whose every node is gone, after a bounded wait,
// with an error that says so (it waited for a node without end).
TEST(ClusterPool, WithoutLocalWorkABatchWithNoNodeFails) {
  auto node = std::make_unique<ForkedNode>(1);
  auto pool = make_pool({.threads = 1, .cluster = node->address, .local_work = false});
  EXPECT_EQ(run_linger(*pool, 4, {10, 10, 0, 0}), RunStatus::completed);
  node.reset();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  auto t0 = std::chrono::steady_clock::now();
  std::string what = within_20_s(
      [&] {
        try {
          RunStatus st = pool->run(linger_batch(4, {10, 10, 0, 0}), [](TaskId, std::vector<uint8_t>) {}, {});
          return std::string("no error, status ") + (st == RunStatus::completed ? "completed" : "cancelled");
        } catch (const nytr::RuntimeError& e) {
          return std::string(e.what());
        }
      },
      "a batch with no node left");
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(what.find("no node of the cluster"), std::string::npos) << what;
  EXPECT_NE(what.find("4 of the batch's 4 tasks"), std::string::npos) << what;
  EXPECT_GE(seconds, 5.0);
  EXPECT_LT(seconds, 12.0);
}

// Silence between batches says nothing about a node (nobody reads its socket then): a pause longer
// than the 2 s a node may stay silent mid-batch must not drop the cluster.
TEST(ClusterPool, APauseBetweenBatchesKeepsTheNodes) {
  ForkedNode node(2);
  auto pool = make_pool({.threads = 1, .cluster = node.address});
  int warnings = nytr::log::warning_count();
  for (int round = 0; round < 2; ++round) {
    if (round == 1) std::this_thread::sleep_for(std::chrono::milliseconds(2600));
    // 100 ms here, 10 ms on the node: the node does most of the batch unless it was dropped.
    RunStatus st = run_linger(*pool, 12, {100, 10, 1, 0});
    EXPECT_EQ(st, RunStatus::completed);
    EXPECT_LE(g_local_ended.load(), 4) << "round " << round << ": the node did little of the batch";
  }
  EXPECT_EQ(nytr::log::warning_count(), warnings);
}

// A client as the wire protocol sees it: one DEALER socket to one node.
class BareClient {
 public:
  explicit BareClient(const std::string& address) : sock_(ctx_, zmq::socket_type::dealer) {
    sock_.set(zmq::sockopt::linger, 0);
    sock_.connect("tcp://" + address);
  }
  void send(wire::Header h, std::span<const std::span<const uint8_t>> frames = {}) {
    ASSERT_GT(net::send(sock_, "", h, frames), 0u);
  }
  // Sends task `task` of batch 1: "test.fetch" of a blob nobody serves.
  void send_fetch_task(uint64_t task) {
    wire::Header h{wire::Type::task};
    h.a = 1;
    h.b = task;
    TaskArgs args = TaskArgs::of(uint64_t(0x5eed0000u + task));
    std::string name = "test.fetch";
    std::span<const uint8_t> frames[] = {net::bytes_of(name), args.bytes()};
    send(h, frames);
  }
  // The next message of `type` within `seconds` (others are skipped), or nothing.
  std::optional<net::Message> wait_for(wire::Type type, double seconds) {
    auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
      net::Received r = net::receive(sock_, false);
      if (r.ok && r.message.header.type == type) return std::move(r.message);
      if (!r.ok) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return std::nullopt;
  }
  zmq::context_t ctx_;
  zmq::socket_t sock_;
};

std::string message_text(const net::Message& m) {
  auto f = m.frames.empty() ? std::span<const uint8_t>() : m.frame(0);
  return std::string(reinterpret_cast<const char*>(f.data()), f.size());
}

// A one-thread node whose thread runs a task of batch 1 that waits for a blob the bare client
// never serves.
class ClusterNode : public testing::Test {
 protected:
  void SetUp() override {
    client.send(wire::Header{wire::Type::hello});
    ASSERT_TRUE(client.wait_for(wire::Type::members, 5)) << "the node does not answer";
    client.send_fetch_task(0);
    ASSERT_TRUE(client.wait_for(wire::Type::blob_get, 5)) << "the task did not ask for its blob";
  }
  ForkedNode node{1};
  BareClient client{node.address};
};

// A node's thread that waits for a blob of a cancelled batch is free at once (before, the wait ran
// its whole minute while the node took no other work on that thread).
TEST_F(ClusterNode, ACancelledTaskStopsWaitingForItsBlob) {
  auto t0 = std::chrono::steady_clock::now();
  wire::Header c{wire::Type::cancel};
  c.a = 1;
  client.send(c);
  auto failure = client.wait_for(wire::Type::failure, 5);
  ASSERT_TRUE(failure) << "the task still waits for its blob after the cancel";
  EXPECT_EQ(failure->header.flags, 2) << "not reported as cancelled: " << message_text(*failure);
  EXPECT_EQ(failure->header.b, 0u);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
}

// A client that falls silent (killed, stopped, or gone without its cancel arriving) loses the fetch
// after the 2 s a member may be silent, and the thread runs other clients' tasks again.
TEST_F(ClusterNode, AFetchFromASilentClientFailsWithinSeconds) {
  auto t0 = std::chrono::steady_clock::now();
  auto failure = client.wait_for(wire::Type::failure, 8);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(failure) << "the fetch still waits after 8 s";
  EXPECT_EQ(failure->header.flags, 1) << "not reported as a fault of the node";
  EXPECT_NE(message_text(*failure).find("sent nothing"), std::string::npos) << message_text(*failure);
  EXPECT_GE(seconds, 1.5);
  EXPECT_LT(seconds, 4.0);

  // The node's one thread serves a pool at once.
  auto pool = make_pool({.threads = 1, .cluster = node.address});
  RunStatus st = run_linger(*pool, 12, {100, 10, 1, 0});
  EXPECT_EQ(st, RunStatus::completed);
  EXPECT_LE(g_local_ended.load(), 4) << "the node did little of the batch";
}

// While the client answers, a slow fetch is not given up: a client that pings keeps its task waiting.
TEST_F(ClusterNode, AFetchFromAClientThatPingsWaits) {
  for (int i = 0; i < 14; ++i) {  // 3.5 s of pings, longer than the 2 s of silence allowed
    client.send(wire::Header{wire::Type::ping});
    ASSERT_FALSE(client.wait_for(wire::Type::failure, 0.25)) << "gave up after " << (i + 1) * 0.25 << " s";
  }
}

// A node's first task builds what the later ones reuse: placement learns the node's speed from the
// run time without that setup, so the fast node takes most of the next batch (before, it was
// learned at 31 times its speed and given nothing more).
TEST(ClusterPool, SetupIsNotLearnedAsRunTime) {
  ForkedNode node(1);
  auto pool = make_pool({.threads = 1, .cluster = node.address});
  auto run_batch = [&](uint32_t n) {
    std::vector<Task> tasks;
    for (uint32_t i = 0; i < n; ++i) tasks.push_back({"test.setup", TaskArgs::of(i), 1.0f});
    std::vector<uint32_t> got(tasks.size(), 0);
    g_setup_local_runs = 0;
    EXPECT_EQ(pool->run(tasks, [&](TaskId id, std::vector<uint8_t> r) { got[id] = result_as<uint32_t>(r); }, {}),
              RunStatus::completed);
    for (uint32_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], i + 7);
  };
  run_batch(8);  // the node sets up in its first task, which ends before this process has done the rest
  // 6 tasks take this process 240 ms, less than the 310 ms the setup would have been learned as.
  // Learned right, the node (10 ms a task) takes 4 or 5 of them.
  run_batch(6);
  EXPECT_LE(g_setup_local_runs.load(), 3) << "the node was given little: its setup was learned as its speed";
}

// Setup scopes nest and only the outermost counts; reading the count resets it.
TEST(SetupScope, CountsTheOutermostScopeOnce) {
  SetupScope::take_thread_seconds();
  {
    SetupScope outer;
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    {
      SetupScope inner;
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
    }
  }
  double s = SetupScope::take_thread_seconds();
  EXPECT_GE(s, 0.058);
  EXPECT_LT(s, 0.5);
  EXPECT_EQ(SetupScope::take_thread_seconds(), 0.0);
  double other = -1;
  std::thread([&] { other = SetupScope::take_thread_seconds(); }).join();
  EXPECT_EQ(other, 0.0) << "the count is per thread";
}

TEST(Registry, GrainIsDeclaredAtRegistration) {
  register_builtin_tasks();
  EXPECT_EQ(task_grain("polatsk.sin"), Grain::fine);
  EXPECT_EQ(task_grain("polatsk.spin"), Grain::coarse);
  EXPECT_THROW(task_grain("no.such.task"), nytr::RuntimeError);
}

TEST(Builtin, SpinResultIsAPureFunctionOfItsArguments) {
  SpinArgs a{123, 0, 64};
  EXPECT_EQ(spin_result(a), spin_result(a));
  SpinArgs b = a;
  b.seed = 124;
  EXPECT_NE(spin_result(a), spin_result(b));
  EXPECT_EQ(spin_result(a).size(), 64u);
}

}  // namespace
}  // namespace polatsk
