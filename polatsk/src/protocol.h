// The cluster wire protocol (private header; polatsk/README.md, "Protocol").
//
// Every message is a ZeroMQ multipart message whose first frame is a fixed 32-byte header, followed
// by the payload frames its type names. The header is little-endian and validated field by field
// before anything else is read; a peer whose message fails validation is dropped and logged.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace polatsk::wire {

inline constexpr uint32_t kMagic = 0x4b535450;  // "PTSK" read as little-endian bytes
inline constexpr uint16_t kVersion = 1;
inline constexpr size_t kHeaderBytes = 32;
inline constexpr size_t kBlobChunk = 256 * 1024;  // bytes per blob chunk
inline constexpr size_t kMaxTaskName = 128;

enum class Type : uint8_t {
  hello = 1,       // client or joining node -> node: a = 1 for a node (payload: its listen address), 0 for a client
  members = 2,     // node -> asker: the member list (payload frame 1, encode_members)
  gossip = 3,      // node -> node: the sender's member list (payload frame 1)
  task = 4,        // client -> node: a = batch, b = task id, c = attempt; frames: name, argument record
  result = 5,      // node -> client: a = batch, b = task id, c = run time in microseconds; frame: result bytes
  failure = 6,     // node -> client: a = batch, b = task id, c = exit code; frame: message
  blob_get = 7,    // node -> client: a = blob hash, b = byte offset
  blob_chunk = 8,  // client -> node: a = blob hash, b = byte offset, c = 1 when the blob is unknown;
                   //                 frames: total size (8 bytes), chunk bytes
  cancel = 9,      // client -> node: a = batch; queued tasks of that batch are dropped
  ping = 10,       // client -> node: a = sequence
  pong = 11,       // node -> client: a = sequence, b = tasks queued or running, c = worker threads
  status = 12,     // anyone -> node: asks for `members` (same as a client hello, without joining)
};
inline constexpr uint8_t kLastType = static_cast<uint8_t>(Type::status);

struct Header {
  Type type = Type::ping;
  uint8_t flags = 0;
  uint64_t a = 0, b = 0;
  uint32_t c = 0;
  uint32_t payload = 0;  // bytes in the frames after the header (checked on receipt)
};

std::vector<uint8_t> encode(const Header& h);

// Why a header was refused (empty when it is valid).
struct Decoded {
  std::optional<Header> header;
  std::string error;  // e.g. "protocol version 0, this node speaks 1"
};
// Checks size, magic, version and type of a header frame; `payload` is the byte count of the frames
// that followed it, compared with the header's own count.
Decoded decode(std::span<const uint8_t> frame, size_t payload);

// One member of the cluster as gossiped (a node's own entry is refreshed by that node only).
struct Member {
  std::string address;     // "tcp://host:port" as the node listens
  uint64_t heartbeat = 0;  // incremented by the node every gossip round
  uint32_t threads = 0;
  float speed = 0;    // calibrated work units per second per thread (higher is faster)
  uint32_t load = 0;  // tasks queued or running
  uint64_t done = 0;  // tasks run since the node started
  double age = 0;     // seconds since the sender last saw the heartbeat grow (not on the wire: local)
};

std::vector<uint8_t> encode_members(const std::vector<Member>& members);
// Throws nytr::RuntimeError naming the byte offset of a malformed list.
std::vector<Member> decode_members(std::span<const uint8_t> bytes);

std::string type_name(Type t);

}  // namespace polatsk::wire
