#include "transport.h"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace polatsk::net {

std::string endpoint(const std::string& host_port, const std::string& flag) {
  std::string s = host_port;
  if (s.rfind("tcp://", 0) == 0) s = s.substr(6);
  size_t colon = s.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == s.size())
    throw nytr::UsageError(flag + " expects HOST:PORT (got '" + host_port + "')");
  std::string port = s.substr(colon + 1);
  if (port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos || std::stoi(port) < 1 ||
      std::stoi(port) > 65535)
    throw nytr::UsageError(flag + ": '" + port + "' is not a port number (1-65535)");
  std::string host = s.substr(0, colon);
  for (char c : host)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == ':' || c == '[' || c == ']' ||
          c == '*'))
      throw nytr::UsageError(flag + ": '" + host + "' is not a host name or address");
  return "tcp://" + host + ":" + port;
}

bool is_loopback(const std::string& tcp_endpoint) {
  std::string s = tcp_endpoint.rfind("tcp://", 0) == 0 ? tcp_endpoint.substr(6) : tcp_endpoint;
  std::string host = s.substr(0, s.rfind(':'));
  return host == "localhost" || host == "::1" || host == "[::1]" || host.rfind("127.", 0) == 0;
}

namespace {

std::string read_key(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw nytr::InputError(path, "", "cannot read the key file (make keys with polatsk-node --make-keys DIR)");
  std::string key;
  std::getline(in, key);
  if (key.size() != 40) throw nytr::InputError(path, "1", "expected a 40-character Z85 CURVE key");
  return key;
}

void write_file(const std::string& path, const std::string& text, mode_t mode) {
  std::ofstream out(path, std::ios::trunc);
  if (!out || !(out << text) || !out.flush()) throw nytr::OutputError(path, "cannot write the key file");
  out.close();
  chmod(path.c_str(), mode);
}

std::pair<std::string, std::string> new_pair() {
  char pub[41], sec[41];
  if (zmq_curve_keypair(pub, sec) != 0)
    throw nytr::RuntimeError("polatsk: this libzmq has no CURVE support (zmq_curve_keypair failed)");
  return {pub, sec};
}

}  // namespace

Keys load_keys(const std::string& dir) {
  Keys k;
  k.dir = dir;
  k.server_public = read_key(dir + "/cluster.public");
  k.server_secret = read_key(dir + "/cluster.secret");
  k.member_public = read_key(dir + "/member.public");
  k.member_secret = read_key(dir + "/member.secret");
  std::string auth = dir + "/authorized_keys";
  std::ifstream in(auth);
  if (!in) throw nytr::InputError(auth, "", "cannot read the list of accepted public keys");
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    if (line.size() != 40) throw nytr::InputError(auth, std::to_string(n), "expected a 40-character Z85 public key");
    k.authorized.insert(line);
  }
  if (k.authorized.empty()) throw nytr::InputError(auth, "", "no public key listed: nobody could connect");
  return k;
}

void make_keys(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw nytr::OutputError(dir, "cannot create the key directory: " + ec.message());
  if (std::filesystem::exists(dir + "/cluster.secret"))
    throw nytr::OutputError(dir, "already holds cluster keys; refusing to overwrite them");
  auto [spub, ssec] = new_pair();
  auto [mpub, msec] = new_pair();
  write_file(dir + "/cluster.public", spub + "\n", 0644);
  write_file(dir + "/cluster.secret", ssec + "\n", 0600);
  write_file(dir + "/member.public", mpub + "\n", 0644);
  write_file(dir + "/member.secret", msec + "\n", 0600);
  write_file(dir + "/authorized_keys", "# public keys allowed into the cluster, one a line\n" + mpub + "\n", 0644);
}

void secure_server(zmq::socket_t& s, const Keys& keys) {
  if (!keys.enabled()) return;
  s.set(zmq::sockopt::curve_server, 1);
  s.set(zmq::sockopt::curve_secretkey, keys.server_secret);
  s.set(zmq::sockopt::zap_domain, std::string("polatsk"));
}

void secure_client(zmq::socket_t& s, const Keys& keys) {
  if (!keys.enabled()) return;
  s.set(zmq::sockopt::curve_serverkey, keys.server_public);
  s.set(zmq::sockopt::curve_publickey, keys.member_public);
  s.set(zmq::sockopt::curve_secretkey, keys.member_secret);
}

Received receive(zmq::socket_t& s, bool routed) {
  Received r;
  std::vector<zmq::message_t> parts;
  for (;;) {
    zmq::message_t m;
    auto got = s.recv(m, parts.empty() ? zmq::recv_flags::dontwait : zmq::recv_flags::none);
    if (!got) return r;  // nothing waiting
    r.bytes += m.size();
    bool more = m.more();
    parts.push_back(std::move(m));
    if (!more) break;
  }
  size_t first = 0;
  if (routed) {
    r.message.route.assign(static_cast<const char*>(parts[0].data()), parts[0].size());
    first = 1;
  }
  if (parts.size() <= first) {
    r.error = "empty message";
    return r;
  }
  size_t payload = 0;
  for (size_t i = first + 1; i < parts.size(); ++i) payload += parts[i].size();
  auto header = std::span<const uint8_t>(static_cast<const uint8_t*>(parts[first].data()), parts[first].size());
  wire::Decoded d = wire::decode(header, payload);
  if (!d.header) {
    r.error = d.error;
    return r;
  }
  r.message.header = *d.header;
  for (size_t i = first + 1; i < parts.size(); ++i) r.message.frames.push_back(std::move(parts[i]));
  r.ok = true;
  return r;
}

size_t send(zmq::socket_t& s, const std::string& route, wire::Header h,
            std::span<const std::span<const uint8_t>> payload) {
  size_t total = 0;
  for (const auto& p : payload) total += p.size();
  h.payload = static_cast<uint32_t>(total);
  std::vector<uint8_t> head = wire::encode(h);
  try {
    if (!route.empty() && !s.send(zmq::buffer(route), zmq::send_flags::sndmore | zmq::send_flags::dontwait)) return 0;
    auto flags = payload.empty() ? zmq::send_flags::dontwait : zmq::send_flags::sndmore | zmq::send_flags::dontwait;
    if (!s.send(zmq::buffer(head), flags)) return 0;
    for (size_t i = 0; i < payload.size(); ++i) {
      auto f = i + 1 == payload.size() ? zmq::send_flags::none : zmq::send_flags::sndmore;
      s.send(zmq::buffer(payload[i].data(), payload[i].size()), f);
    }
  } catch (const zmq::error_t& e) {
    if (e.num() == EHOSTUNREACH || e.num() == EAGAIN) return 0;
    throw;
  }
  return head.size() + total + route.size();
}

double calibrate(double seconds) {
  auto start = Clock::now();
  volatile double sink = 0;
  double x = 0.5;
  long iterations = 0;
  while (seconds_since(start) < seconds) {
    for (int i = 0; i < 10000; ++i) x = std::sin(x) + 0.5;
    iterations += 10000;
  }
  sink = x;
  (void)sink;
  return double(iterations) / seconds_since(start) / 1e6;
}

Wakeup::Wakeup() : fd_(eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
  if (fd_ < 0) throw nytr::RuntimeError(std::string("polatsk: eventfd failed: ") + std::strerror(errno));
}

Wakeup::~Wakeup() { ::close(fd_); }

void Wakeup::notify() {
  uint64_t one = 1;
  // Only fails when the counter would overflow, and then the poller is woken already.
  [[maybe_unused]] ssize_t n = ::write(fd_, &one, sizeof one);
}

void Wakeup::clear() {
  uint64_t count;
  [[maybe_unused]] ssize_t n = ::read(fd_, &count, sizeof count);
}

int wait(std::span<WaitItem> items, std::chrono::milliseconds timeout) {
  int ready = 0;
  for (WaitItem& w : items) {
    w.item.revents = 0;
    if (!w.item.socket || w.quiet) continue;
    int events = 0;
    size_t size = sizeof events;
    // A failure (the context ends, a signal) reports the socket ready: its receive says why.
    if (zmq_getsockopt(w.item.socket, ZMQ_EVENTS, &events, &size) != 0 || (events & ZMQ_POLLIN)) {
      w.item.revents = ZMQ_POLLIN;
      ++ready;
    }
  }
  std::vector<pollfd> fds;
  fds.reserve(items.size());
  for (const WaitItem& w : items) {
    if (ready && w.item.socket) continue;  // only the plain descriptors, without waiting
    int fd = w.item.fd;
    if (w.item.socket) {
      size_t size = sizeof fd;
      if (zmq_getsockopt(w.item.socket, ZMQ_FD, &fd, &size) != 0) fd = -1;
    }
    fds.push_back({fd, POLLIN, 0});
  }
  if (fds.empty()) return ready;
  int rc = ::poll(fds.data(), fds.size(), ready ? 0 : int(timeout.count()));
  if (rc <= 0) return ready;  // timeout or EINTR
  size_t k = 0;
  for (WaitItem& w : items) {
    if (ready && w.item.socket) continue;
    if (fds[k++].revents & (POLLIN | POLLERR | POLLHUP)) {
      w.item.revents = ZMQ_POLLIN;
      ++ready;
    }
  }
  return ready;
}

int poll(zmq::pollitem_t* items, size_t count, std::chrono::milliseconds timeout) {
  try {
    return zmq::poll(items, count, timeout);
  } catch (const zmq::error_t& e) {
    if (e.num() == EINTR) return 0;
    throw;
  }
}

std::span<const uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

}  // namespace polatsk::net
