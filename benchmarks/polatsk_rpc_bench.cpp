// The baselines of benchmarks/polatsk_bench.sh: the same remote sin() call (16-byte argument,
// 8-byte result) over a plain ZeroMQ REQ/REP loop and over gRPC unary calls, server and client in
// separate processes on loopback, as polatsk-node and polatsk-batch are. Two floors beside them:
// a DEALER/ROUTER ping-pong on the sockets and options polatsk uses (zmq_poll, then a non-blocking
// receive, as its client and node wait), and a blocking TCP socket pair (TCP_NODELAY), the kernel's
// loopback round trip with no messaging library at all.
//
//   polatsk_rpc_bench zmq-server PORT | zmq-client PORT CALLS              (REQ/REP)
//   polatsk_rpc_bench router-server PORT | dealer-client PORT CALLS        (DEALER/ROUTER + zmq_poll)
//   polatsk_rpc_bench tcp-server PORT | tcp-client PORT CALLS
//   polatsk_rpc_bench grpc-server PORT | grpc-client PORT CALLS [WINDOW]   (WINDOW > 1: pipelined, async)
// A client prints "CALLS calls SECONDS s per_call_us US calls_per_s N".
#include <grpcpp/grpcpp.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "polatsk_sin.grpc.pb.h"

namespace {

double sin_rounds(double x, uint32_t rounds) {
  for (uint32_t i = 0; i < rounds; ++i) x = std::sin(x) + 0.5;
  return x;
}

struct Request {
  double x;
  uint32_t rounds, pad;
};

void report(long calls, double seconds) {
  std::printf("%ld calls %.6f s per_call_us %.3f calls_per_s %.0f\n", calls, seconds, seconds / calls * 1e6,
              calls / seconds);
}

int run_zmq_server(const std::string& port) {
  zmq::context_t ctx;
  zmq::socket_t rep(ctx, zmq::socket_type::rep);
  rep.bind("tcp://127.0.0.1:" + port);
  for (;;) {
    zmq::message_t m;
    if (!rep.recv(m)) continue;
    Request r{};
    std::memcpy(&r, m.data(), std::min(m.size(), sizeof r));
    double y = sin_rounds(r.x, r.rounds);
    rep.send(zmq::buffer(&y, sizeof y), zmq::send_flags::none);
  }
}

int run_zmq_client(const std::string& port, long calls) {
  zmq::context_t ctx;
  zmq::socket_t req(ctx, zmq::socket_type::req);
  req.connect("tcp://127.0.0.1:" + port);
  double sum = 0;
  auto start = std::chrono::steady_clock::now();
  for (long i = 0; i < calls; ++i) {
    Request r{0.001 * double(i), 1, 0};
    req.send(zmq::buffer(&r, sizeof r), zmq::send_flags::none);
    zmq::message_t m;
    (void)req.recv(m);
    double y;
    std::memcpy(&y, m.data(), sizeof y);
    sum += y;
  }
  report(calls, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return sum > 0 ? 0 : 1;
}

// Waits on the socket as polatsk does (zmq_poll, then receive without blocking) and reads every frame.
std::vector<zmq::message_t> poll_receive(zmq::socket_t& s) {
  std::vector<zmq::message_t> parts;
  for (;;) {
    zmq::pollitem_t item{s.handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, std::chrono::milliseconds(5));
    zmq::message_t m;
    if (!s.recv(m, zmq::recv_flags::dontwait)) continue;
    bool more = m.more();
    parts.push_back(std::move(m));
    while (more) {
      zmq::message_t next;
      (void)s.recv(next);
      more = next.more();
      parts.push_back(std::move(next));
    }
    return parts;
  }
}

int run_router_server(const std::string& port) {
  zmq::context_t ctx;
  zmq::socket_t router(ctx, zmq::socket_type::router);
  router.set(zmq::sockopt::linger, 0);
  router.set(zmq::sockopt::sndhwm, 100000);
  router.set(zmq::sockopt::rcvhwm, 100000);
  router.bind("tcp://127.0.0.1:" + port);
  for (;;) {
    std::vector<zmq::message_t> parts = poll_receive(router);
    if (parts.size() != 2) continue;
    Request r{};
    std::memcpy(&r, parts[1].data(), std::min(parts[1].size(), sizeof r));
    double y = sin_rounds(r.x, r.rounds);
    router.send(parts[0], zmq::send_flags::sndmore | zmq::send_flags::dontwait);
    router.send(zmq::buffer(&y, sizeof y), zmq::send_flags::dontwait);
  }
}

int run_dealer_client(const std::string& port, long calls) {
  zmq::context_t ctx;
  zmq::socket_t dealer(ctx, zmq::socket_type::dealer);
  dealer.set(zmq::sockopt::linger, 0);
  dealer.set(zmq::sockopt::sndhwm, 200000);
  dealer.set(zmq::sockopt::rcvhwm, 200000);
  dealer.set(zmq::sockopt::immediate, 1);
  dealer.connect("tcp://127.0.0.1:" + port);
  double sum = 0;
  auto start = std::chrono::steady_clock::now();
  for (long i = 0; i < calls; ++i) {
    Request r{0.001 * double(i), 1, 0};
    // With ZMQ_IMMEDIATE a send fails until the connection is up: retry (only the first call waits).
    while (!dealer.send(zmq::buffer(&r, sizeof r), zmq::send_flags::dontwait))
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    if (i == 0) start = std::chrono::steady_clock::now();
    std::vector<zmq::message_t> parts = poll_receive(dealer);
    double y;
    std::memcpy(&y, parts[0].data(), sizeof y);
    sum += y;
  }
  report(calls, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return sum > 0 ? 0 : 1;
}

bool read_all(int fd, void* data, size_t n) {
  auto* p = static_cast<char*>(data);
  while (n > 0) {
    ssize_t got = ::read(fd, p, n);
    if (got <= 0) return false;
    p += got;
    n -= size_t(got);
  }
  return true;
}

int tcp_socket() {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  return fd;
}

sockaddr_in loopback(const std::string& port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(uint16_t(std::stoi(port)));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

int run_tcp_server(const std::string& port) {
  int fd = tcp_socket();
  sockaddr_in a = loopback(port);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd, 16) != 0) {
    std::perror("tcp-server");
    return 1;
  }
  for (;;) {
    int c = ::accept(fd, nullptr, nullptr);
    if (c < 0) continue;
    int one = 1;
    ::setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    Request r{};
    while (read_all(c, &r, sizeof r)) {
      double y = sin_rounds(r.x, r.rounds);
      if (::write(c, &y, sizeof y) != sizeof y) break;
    }
    ::close(c);
  }
}

int run_tcp_client(const std::string& port, long calls) {
  int fd = tcp_socket();
  sockaddr_in a = loopback(port);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    std::perror("tcp-client");
    return 1;
  }
  double sum = 0;
  auto start = std::chrono::steady_clock::now();
  for (long i = 0; i < calls; ++i) {
    Request r{0.001 * double(i), 1, 0};
    double y;
    if (::write(fd, &r, sizeof r) != sizeof r || !read_all(fd, &y, sizeof y)) {
      std::perror("tcp-client");
      return 1;
    }
    sum += y;
  }
  report(calls, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  ::close(fd);
  return sum > 0 ? 0 : 1;
}

class SinService final : public polatskbench::Sin::Service {
  grpc::Status Call(grpc::ServerContext*, const polatskbench::SinRequest* req, polatskbench::SinReply* rep) override {
    rep->set_y(sin_rounds(req->x(), req->rounds()));
    return grpc::Status::OK;
  }
};

int run_grpc_server(const std::string& port) {
  SinService service;
  grpc::ServerBuilder builder;
  builder.AddListeningPort("127.0.0.1:" + port, grpc::InsecureServerCredentials());
  builder.RegisterService(&service);
  auto server = builder.BuildAndStart();
  server->Wait();
  return 0;
}

int run_grpc_client(const std::string& port, long calls, int window) {
  auto channel = grpc::CreateChannel("127.0.0.1:" + port, grpc::InsecureChannelCredentials());
  auto stub = polatskbench::Sin::NewStub(channel);
  double sum = 0;
  auto start = std::chrono::steady_clock::now();
  if (window <= 1) {
    for (long i = 0; i < calls; ++i) {
      grpc::ClientContext ctx;
      polatskbench::SinRequest req;
      req.set_x(0.001 * double(i));
      req.set_rounds(1);
      polatskbench::SinReply rep;
      grpc::Status s = stub->Call(&ctx, req, &rep);
      if (!s.ok()) {
        std::fprintf(stderr, "grpc: %s\n", s.error_message().c_str());
        return 1;
      }
      sum += rep.y();
    }
  } else {
    struct Call {
      grpc::ClientContext ctx;
      polatskbench::SinReply rep;
      grpc::Status status;
      std::unique_ptr<grpc::ClientAsyncResponseReader<polatskbench::SinReply>> reader;
    };
    grpc::CompletionQueue cq;
    long issued = 0, done = 0;
    auto issue = [&] {
      auto* c = new Call;
      polatskbench::SinRequest req;
      req.set_x(0.001 * double(issued++));
      req.set_rounds(1);
      c->reader = stub->AsyncCall(&c->ctx, req, &cq);
      c->reader->Finish(&c->rep, &c->status, c);
    };
    for (int i = 0; i < window && issued < calls; ++i) issue();
    void* tag;
    bool ok;
    while (done < calls && cq.Next(&tag, &ok)) {
      auto* c = static_cast<Call*>(tag);
      if (!ok || !c->status.ok()) {
        std::fprintf(stderr, "grpc: %s\n", c->status.error_message().c_str());
        return 1;
      }
      sum += c->rep.y();
      delete c;
      ++done;
      if (issued < calls) issue();
    }
  }
  report(calls, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return sum > 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: polatsk_rpc_bench zmq-server|zmq-client|router-server|dealer-client|tcp-server|tcp-client|"
                 "grpc-server|grpc-client PORT [CALLS [WINDOW]]\n");
    return 2;
  }
  std::string mode = argv[1], port = argv[2];
  long calls = argc > 3 ? std::stol(argv[3]) : 10000;
  int window = argc > 4 ? std::stoi(argv[4]) : 1;
  if (mode == "zmq-server") return run_zmq_server(port);
  if (mode == "zmq-client") return run_zmq_client(port, calls);
  if (mode == "router-server") return run_router_server(port);
  if (mode == "dealer-client") return run_dealer_client(port, calls);
  if (mode == "tcp-server") return run_tcp_server(port);
  if (mode == "tcp-client") return run_tcp_client(port, calls);
  if (mode == "grpc-server") return run_grpc_server(port);
  if (mode == "grpc-client") return run_grpc_client(port, calls, window);
  std::fprintf(stderr, "polatsk_rpc_bench: unknown mode %s\n", mode.c_str());
  return 2;
}
