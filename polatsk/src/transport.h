// ZeroMQ plumbing shared by the cluster client and the node (private header): endpoints, CURVE keys,
// sending and validating protocol messages.
#pragma once

#include <chrono>
#include <set>
#include <span>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "protocol.h"

namespace polatsk::net {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// "host:port" (or "tcp://host:port") -> "tcp://host:port"; throws nytr::UsageError naming `flag`.
std::string endpoint(const std::string& host_port, const std::string& flag);
// True for 127.0.0.0/8, ::1 and "localhost".
bool is_loopback(const std::string& tcp_endpoint);

// CURVE keys of a cluster (polatsk/README.md, "Security"). Every member shares the directory made by
// `polatsk-node --make-keys DIR`: the cluster's server key pair, this member's key pair, and the
// public keys allowed in (authorized_keys, one Z85 key a line).
struct Keys {
  std::string dir;
  std::string server_public, server_secret, member_public, member_secret;
  std::set<std::string> authorized;
  bool enabled() const { return !dir.empty(); }
};
// Throws nytr::InputError naming the file (and line) that is missing or malformed.
Keys load_keys(const std::string& dir);
// Writes a new key directory; throws nytr::OutputError when it cannot, or when DIR already holds keys.
void make_keys(const std::string& dir);

void secure_server(zmq::socket_t& s, const Keys& keys);  // no-op without keys
void secure_client(zmq::socket_t& s, const Keys& keys);

// A received message, header validated against the frames that followed it.
struct Message {
  std::string route;  // ROUTER sockets: the sender's routing id; empty on DEALER sockets
  wire::Header header;
  std::vector<zmq::message_t> frames;  // the payload frames after the header
  std::span<const uint8_t> frame(size_t i) const {
    return {static_cast<const uint8_t*>(frames[i].data()), frames[i].size()};
  }
};
struct Received {
  bool ok = false;
  Message message;
  std::string error;  // why the message was refused
  size_t bytes = 0;   // bytes received in all frames (wire accounting)
};
// Receives one whole multipart message without waiting; `routed` for ROUTER sockets. Returns
// ok=false with an empty error when nothing was waiting.
Received receive(zmq::socket_t& s, bool routed);

// Sends header + payload frames (to `route` first on a ROUTER socket) without blocking; returns the
// bytes sent, or 0 when the socket would block (the peer is gone or its queue is full).
size_t send(zmq::socket_t& s, const std::string& route, wire::Header h,
            std::span<const std::span<const uint8_t>> payload);
inline size_t send(zmq::socket_t& s, const std::string& route, const wire::Header& h) {
  return send(s, route, h, std::span<const std::span<const uint8_t>>{});
}

std::span<const uint8_t> bytes_of(const std::string& s);

// Wakes the thread that polls the sockets from another thread of the same process (a task finished,
// a blob is wanted). An eventfd polled beside the ZeroMQ sockets as a plain file descriptor: zmq_poll
// checks every ZeroMQ socket it is given twice per call, at two system calls each, which an inproc
// socket for this purpose cost on every wait of the latency path.
class Wakeup {
 public:
  Wakeup();
  ~Wakeup();
  Wakeup(const Wakeup&) = delete;
  Wakeup& operator=(const Wakeup&) = delete;
  void notify();  // any thread
  void clear();   // the polling thread, before it looks at what it was woken for
  zmq::pollitem_t item() const { return {nullptr, fd_, ZMQ_POLLIN, 0}; }

 private:
  int fd_ = -1;
};

// zmq_poll without the checks it repeats on every call, which the latency path pays at two system
// calls each on a virtual machine (about 1.5 us apiece on the benchmark's). zmq_poll first polls every
// descriptor without waiting, then asks each ZeroMQ socket for its events, before it waits. Here a
// socket marked `quiet` (its last operation was a receive that found it empty, which processed all
// its pending commands) is not asked at all: its ZMQ_FD turns readable when anything arrives. Other
// ZeroMQ sockets are asked once (ZMQ_EVENTS); if one holds a message, the call returns at once (the
// plain descriptors are looked at too, without waiting). A ZeroMQ socket reported ready may hold
// nothing (its descriptor signals every command, not only messages): the caller reads it until it is
// empty, or leaves it un-quiet so that it is asked next time. EINTR counts as nothing ready.
struct WaitItem {
  zmq::pollitem_t item;  // socket, or a plain fd with socket null; revents set on return
  bool quiet = false;
};
int wait(std::span<WaitItem> items, std::chrono::milliseconds timeout);

// zmq::poll that treats a signal (EINTR: SIGINT/SIGTERM while waiting) as "nothing ready"; the
// caller then sees interrupt_requested().
int poll(zmq::pollitem_t* items, size_t count, std::chrono::milliseconds timeout);

// Work units per second of one thread (millions of sin() calls per second, measured for `seconds`): the
// speed a node reports before it has run any task.
double calibrate(double seconds = 0.03);

}  // namespace polatsk::net
