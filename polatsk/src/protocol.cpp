#include "protocol.h"

#include <cstring>

#include "core/error.h"

namespace polatsk::wire {
namespace {

template <class T>
void put(std::vector<uint8_t>& out, size_t at, T v) {
  static_assert(std::is_integral_v<T>);
  for (size_t i = 0; i < sizeof(T); ++i) out[at + i] = static_cast<uint8_t>(static_cast<uint64_t>(v) >> (8 * i));
}
template <class T>
T get(std::span<const uint8_t> in, size_t at) {
  uint64_t v = 0;
  for (size_t i = 0; i < sizeof(T); ++i) v |= uint64_t(in[at + i]) << (8 * i);
  return static_cast<T>(v);
}

struct Writer {
  std::vector<uint8_t> out;
  template <class T>
  void num(T v) {
    size_t at = out.size();
    out.resize(at + sizeof(T));
    put(out, at, v);
  }
  void f32(float f) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    num(u);
  }
  void f64(double d) {
    uint64_t u;
    std::memcpy(&u, &d, 8);
    num(u);
  }
};

struct Reader {
  std::span<const uint8_t> in;
  size_t at = 0;
  void need(size_t n, const char* what) {
    if (in.size() - at < n)
      throw nytr::RuntimeError("polatsk: member list truncated at byte " + std::to_string(at) + " (reading " + what +
                               ")");
  }
  template <class T>
  T num(const char* what) {
    need(sizeof(T), what);
    T v = get<T>(in, at);
    at += sizeof(T);
    return v;
  }
  float f32(const char* what) {
    uint32_t u = num<uint32_t>(what);
    float f;
    std::memcpy(&f, &u, 4);
    return f;
  }
  double f64(const char* what) {
    uint64_t u = num<uint64_t>(what);
    double d;
    std::memcpy(&d, &u, 8);
    return d;
  }
};

}  // namespace

std::vector<uint8_t> encode(const Header& h) {
  std::vector<uint8_t> out(kHeaderBytes, 0);
  put(out, 0, kMagic);
  put(out, 4, kVersion);
  out[6] = static_cast<uint8_t>(h.type);
  out[7] = h.flags;
  put(out, 8, h.a);
  put(out, 16, h.b);
  put(out, 24, h.c);
  put(out, 28, h.payload);
  return out;
}

Decoded decode(std::span<const uint8_t> frame, size_t payload) {
  Decoded d;
  if (frame.size() != kHeaderBytes) {
    d.error = "header frame of " + std::to_string(frame.size()) + " bytes, expected " + std::to_string(kHeaderBytes);
    return d;
  }
  if (get<uint32_t>(frame, 0) != kMagic) {
    d.error = "bad magic at byte 0 (not a polatsk message)";
    return d;
  }
  uint16_t version = get<uint16_t>(frame, 4);
  if (version != kVersion) {
    d.error = "protocol version " + std::to_string(version) + ", this build speaks " + std::to_string(kVersion);
    return d;
  }
  uint8_t type = frame[6];
  if (type == 0 || type > kLastType) {
    d.error = "unknown message type " + std::to_string(type) + " at byte 6";
    return d;
  }
  Header h;
  h.type = static_cast<Type>(type);
  h.flags = frame[7];
  h.a = get<uint64_t>(frame, 8);
  h.b = get<uint64_t>(frame, 16);
  h.c = get<uint32_t>(frame, 24);
  h.payload = get<uint32_t>(frame, 28);
  if (h.payload != payload) {
    d.error = "header announces " + std::to_string(h.payload) + " payload bytes at byte 28, " +
              std::to_string(payload) + " arrived";
    return d;
  }
  d.header = h;
  return d;
}

std::vector<uint8_t> encode_members(const std::vector<Member>& members) {
  Writer w;
  w.num(static_cast<uint16_t>(members.size()));
  for (const Member& m : members) {
    w.num(static_cast<uint16_t>(m.address.size()));
    w.out.insert(w.out.end(), m.address.begin(), m.address.end());
    w.num(m.heartbeat);
    w.num(m.threads);
    w.f32(m.speed);
    w.num(m.load);
    w.num(m.done);
    w.f64(m.age);
  }
  return std::move(w.out);
}

std::vector<Member> decode_members(std::span<const uint8_t> bytes) {
  Reader r{bytes};
  uint16_t n = r.num<uint16_t>("member count");
  std::vector<Member> members;
  members.reserve(n);
  for (uint16_t i = 0; i < n; ++i) {
    Member m;
    uint16_t len = r.num<uint16_t>("address length");
    if (len == 0 || len > 255)
      throw nytr::RuntimeError("polatsk: member address of " + std::to_string(len) + " bytes at byte " +
                               std::to_string(r.at - 2));
    r.need(len, "address");
    m.address.assign(reinterpret_cast<const char*>(bytes.data() + r.at), len);
    if (m.address.rfind("tcp://", 0) != 0)
      throw nytr::RuntimeError("polatsk: member address '" + m.address + "' at byte " + std::to_string(r.at) +
                               " is not tcp://host:port");
    r.at += len;
    m.heartbeat = r.num<uint64_t>("heartbeat");
    m.threads = r.num<uint32_t>("threads");
    m.speed = r.f32("speed");
    m.load = r.num<uint32_t>("load");
    m.done = r.num<uint64_t>("done");
    m.age = r.f64("age");
    if (!(m.speed >= 0) || m.threads > 4096 || !(m.age >= 0))
      throw nytr::RuntimeError("polatsk: member '" + m.address + "' has impossible figures (threads " +
                               std::to_string(m.threads) + ", speed " + std::to_string(m.speed) + ")");
    members.push_back(std::move(m));
  }
  if (r.at != bytes.size())
    throw nytr::RuntimeError("polatsk: " + std::to_string(bytes.size() - r.at) + " stray bytes after the member list");
  return members;
}

std::string type_name(Type t) {
  switch (t) {
    case Type::hello:
      return "hello";
    case Type::members:
      return "members";
    case Type::gossip:
      return "gossip";
    case Type::task:
      return "task";
    case Type::result:
      return "result";
    case Type::failure:
      return "failure";
    case Type::blob_get:
      return "blob_get";
    case Type::blob_chunk:
      return "blob_chunk";
    case Type::cancel:
      return "cancel";
    case Type::ping:
      return "ping";
    case Type::pong:
      return "pong";
    case Type::status:
      return "status";
  }
  return "?";
}

}  // namespace polatsk::wire
