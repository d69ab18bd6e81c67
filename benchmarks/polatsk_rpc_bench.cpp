// The baselines of benchmarks/polatsk_bench.sh: the same remote sin() call (16-byte argument,
// 8-byte result) over a plain ZeroMQ REQ/REP loop and over gRPC unary calls, server and client in
// separate processes on loopback, as polatsk-node and polatsk-batch are.
//
//   polatsk_rpc_bench zmq-server PORT | zmq-client PORT CALLS
//   polatsk_rpc_bench grpc-server PORT | grpc-client PORT CALLS [WINDOW]   (WINDOW > 1: pipelined, async)
// A client prints "CALLS calls SECONDS s per_call_us US calls_per_s N".
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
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
                 "usage: polatsk_rpc_bench zmq-server|zmq-client|grpc-server|grpc-client PORT [CALLS [WINDOW]]\n");
    return 2;
  }
  std::string mode = argv[1], port = argv[2];
  long calls = argc > 3 ? std::stol(argv[3]) : 10000;
  int window = argc > 4 ? std::stoi(argv[4]) : 1;
  if (mode == "zmq-server") return run_zmq_server(port);
  if (mode == "zmq-client") return run_zmq_client(port, calls);
  if (mode == "grpc-server") return run_grpc_server(port);
  if (mode == "grpc-client") return run_grpc_client(port, calls, window);
  std::fprintf(stderr, "polatsk_rpc_bench: unknown mode %s\n", mode.c_str());
  return 2;
}
