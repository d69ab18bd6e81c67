// Unit tests of the cluster backend's parts that need no second process: the wire header, the
// member list, endpoints, keys and the placement policies. The multi-process tests are in
// tests/cluster.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "core/error.h"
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
