// scene/params.h — the one typed dictionary every scene value is read through.
//
// A Params wraps a JSON object together with the file and the JSON path it came from. Getters check
// the type (an error names the JSON path and says what was expected) and remember which keys were
// read, so report_unused() can warn about keys nobody read (after pbrt-v4's ReportUnused).
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/math.h"

namespace nytr::scene {

class Params {
 public:
  Params(const nlohmann::json& j, std::string file, std::string path);

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  std::string path_of(const std::string& key) const { return path_ + "/" + key; }
  const nlohmann::json& raw() const { return j_; }

  bool has(const std::string& key) const;
  // Getters mark the key as read. Without a default, a missing key is an error.
  float get_float(const std::string& key, std::optional<float> def = std::nullopt, float lo = -3.4e38f,
                  float hi = 3.4e38f) const;
  int get_int(const std::string& key, std::optional<int> def = std::nullopt, int lo = INT32_MIN,
              int hi = INT32_MAX) const;
  bool get_bool(const std::string& key, std::optional<bool> def = std::nullopt) const;
  std::string get_string(const std::string& key, std::optional<std::string> def = std::nullopt) const;
  Vec3 get_vec3(const std::string& key, std::optional<Vec3> def = std::nullopt) const;
  // A number (grey) or [r, g, b], each component ≥ 0.
  Color get_color(const std::string& key, std::optional<Color> def = std::nullopt) const;
  // The raw JSON value (marked read); missing -> nullptr.
  const nlohmann::json* get_json(const std::string& key) const;
  Params child(const std::string& key) const;                  // an object (error if not)
  std::vector<Params> children(const std::string& key) const;  // an array of objects

  // Warns about every key of this object that no getter asked for.
  void report_unused() const;
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

 private:
  const nlohmann::json& at(const std::string& key) const;
  const nlohmann::json& j_;
  std::string file_, path_;
  std::shared_ptr<std::set<std::string>> used_;
};

// The candidate nearest to a mistyped key (case-insensitive edit distance of at most a third of its
// length, 1 to 3), or "" when none is that close: the "did you mean" of unknown-key warnings.
std::string closest_key(const std::string& key, const std::set<std::string>& candidates);

// Applies one --set override "a.b.0.c=value" to a JSON document: dots separate object keys and
// array indices; the value is parsed as JSON when it is valid JSON, else taken as a string.
// Missing objects along the path are created. Throws UsageError on a malformed override.
void apply_override(nlohmann::json& doc, const std::string& assignment);

}  // namespace nytr::scene
