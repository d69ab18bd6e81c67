// rogue-node: a cluster member that misbehaves, for tests/cluster. It joins by gossip like a real
// node, answers pings, and answers every task it is given in one wrong way (--mode):
//   garbage  a header frame of random bytes
//   version  a well-formed result with protocol version 0 (an old build)
//   unasked  a result for a task id it was never given
//   fail     a task failure the real task would not have (the client must not believe it)
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <random>
#include <thread>

#include "core/tool.h"
#include "polatsk/interrupt.h"
#include "protocol.h"
#include "transport.h"

using namespace polatsk;

int main(int argc, char** argv) {
  CLI::App app{"rogue-node: a misbehaving polatsk cluster member (tests only)"};
  nytr::CommonOptions common;
  nytr::add_common_options(app, common, false);
  std::string listen, join, mode = "garbage";
  app.add_option("--listen", listen)->required();
  app.add_option("--join", join)->required();
  app.add_option("--mode", mode)->check(CLI::IsMember({"garbage", "version", "unasked", "fail"}));
  return nytr::run_tool("rogue-node", app, argc, argv, common, [&]() -> int {
    std::string self = net::endpoint(listen, "--listen");
    zmq::context_t ctx;
    zmq::socket_t router(ctx, zmq::socket_type::router);
    router.set(zmq::sockopt::linger, 0);
    router.bind(self);
    zmq::socket_t seed(ctx, zmq::socket_type::dealer);
    seed.set(zmq::sockopt::linger, 0);
    seed.connect(net::endpoint(join, "--join"));
    std::mt19937 rng(static_cast<uint32_t>(::getpid()));
    InterruptGuard guard;
    uint64_t heartbeat = 0;
    auto next = net::Clock::now();
    while (!interrupt_requested()) {
      if (net::Clock::now() >= next) {
        wire::Member me;
        me.address = self;
        me.heartbeat = ++heartbeat;
        me.threads = 4;
        me.speed = 1000;  // claims to be very fast, to be picked often
        auto list = wire::encode_members({me});
        std::span<const uint8_t> frames[] = {list};
        net::send(seed, "", wire::Header{wire::Type::gossip}, frames);
        next = net::Clock::now() + std::chrono::milliseconds(200);
      }
      zmq::pollitem_t item{router.handle(), 0, ZMQ_POLLIN, 0};
      net::poll(&item, 1, std::chrono::milliseconds(20));
      for (;;) {
        net::Received r = net::receive(router, true);
        if (!r.ok) break;
        const wire::Header& h = r.message.header;
        const std::string& route = r.message.route;
        if (h.type == wire::Type::ping) {
          wire::Header p{wire::Type::pong, 0, h.a, 0, 4};
          net::send(router, route, p);
        } else if (h.type == wire::Type::hello || h.type == wire::Type::status) {
          wire::Member me;
          me.address = self;
          me.heartbeat = heartbeat;
          me.threads = 4;
          me.speed = 1000;
          auto list = wire::encode_members({me});
          std::span<const uint8_t> frames[] = {list};
          net::send(router, route, wire::Header{wire::Type::members}, frames);
        } else if (h.type == wire::Type::task) {
          std::vector<uint8_t> junk(8, 0x5a);
          std::span<const uint8_t> frames[] = {junk};
          if (mode == "garbage") {
            std::vector<uint8_t> head(wire::kHeaderBytes);
            for (auto& b : head) b = uint8_t(rng());
            router.send(zmq::buffer(route), zmq::send_flags::sndmore);
            router.send(zmq::buffer(head), zmq::send_flags::sndmore);
            router.send(zmq::buffer(junk), zmq::send_flags::none);
          } else if (mode == "version") {
            wire::Header res{wire::Type::result, 0, h.a, h.b, 1, 8};
            auto head = wire::encode(res);
            head[4] = 0;
            head[5] = 0;
            router.send(zmq::buffer(route), zmq::send_flags::sndmore);
            router.send(zmq::buffer(head), zmq::send_flags::sndmore);
            router.send(zmq::buffer(junk), zmq::send_flags::none);
          } else if (mode == "unasked") {
            net::send(router, route, wire::Header{wire::Type::result, 0, h.a, h.b + 100000, 1}, frames);
          } else {
            std::string msg = "rogue failure";
            std::span<const uint8_t> m[] = {net::bytes_of(msg)};
            net::send(router, route, wire::Header{wire::Type::failure, 0, h.a, h.b, 3}, m);
          }
        }
      }
    }
    return 0;
  });
}
