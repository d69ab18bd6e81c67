// core/json.h — the one JSON parser of every file a tool reads (scene, glTF, .nyg material trees,
// frame manifests, --set values).
//
// parse_json refuses, with the file and the line and column, what nlohmann::json would accept but the
// rest of nytr cannot carry: nesting deeper than kMaxJsonDepth (serialising and destroying a tree
// recurse over its depth), numbers outside double's range ("1e400") and text larger than the cap.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace nytr {

// Deepest nesting of arrays and objects accepted. A scene is about 8 levels deep, a glTF about 10.
inline constexpr int kMaxJsonDepth = 256;
// Largest JSON text accepted (scene files, material trees, manifests): 256 MiB.
inline constexpr uint64_t kMaxJsonBytes = uint64_t(256) << 20;

// Parses `text`; throws InputError(file, "line L, column C", ...) on invalid JSON, too deep nesting or
// a number out of range. `file` names the source in the message (a file name, or e.g. "--set x").
nlohmann::json parse_json(const std::string& text, const std::string& file, int max_depth = kMaxJsonDepth);
// read_file_text(path, kMaxJsonBytes), then parse_json.
nlohmann::json read_json_file(const std::string& path, int max_depth = kMaxJsonDepth);

// Byte offset of the first bracket nested deeper than `max_depth` arrays and objects (brackets in
// strings do not count), or std::string::npos: the check parse_json makes before parsing.
size_t json_depth_exceeded_at(const std::string& text, int max_depth = kMaxJsonDepth);

// "line L, column C" of byte `offset` in `text` (1-based; offsets past the end give the end).
std::string text_position(const std::string& text, size_t offset);

}  // namespace nytr
