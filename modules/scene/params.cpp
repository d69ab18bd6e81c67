#include "scene/params.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <mutex>
#include <vector>

#include "core/error.h"
#include "core/json.h"
#include "core/log.h"

namespace nytr::scene {

using json = nlohmann::json;

Params::Params(const json& j, std::string file, std::string path)
    : j_(j), file_(std::move(file)), path_(std::move(path)), used_(std::make_shared<std::set<std::string>>()) {
  if (!j_.is_object()) throw InputError(file_, path_.empty() ? "/" : path_, "expected an object");
}

void Params::fail(const std::string& key, const std::string& message) const {
  throw InputError(file_, key.empty() ? path_ : path_of(key), message);
}

bool Params::has(const std::string& key) const { return j_.contains(key); }

const json& Params::at(const std::string& key) const {
  used_->insert(key);
  return j_.at(key);
}

namespace {
// A number that is finite as the float it will be stored in (1e39 is finite as a double only).
bool finite_number(const json& v) { return v.is_number() && std::isfinite(static_cast<float>(v.get<double>())); }
}  // namespace

float Params::get_float(const std::string& key, std::optional<float> def, float lo, float hi) const {
  if (!has(key)) {
    if (!def) fail(key, "missing required number");
    used_->insert(key);
    return *def;
  }
  const json& v = at(key);
  if (!finite_number(v)) fail(key, "expected a finite number (within the float range), got " + v.dump());
  float f = v.get<float>();
  if (f < lo || f > hi) fail(key, "value " + v.dump() + " outside [" + json(lo).dump() + ", " + json(hi).dump() + "]");
  return f;
}

int Params::get_int(const std::string& key, std::optional<int> def, int lo, int hi) const {
  if (!has(key)) {
    if (!def) fail(key, "missing required integer");
    used_->insert(key);
    return *def;
  }
  const json& v = at(key);
  if (!v.is_number_integer()) fail(key, "expected an integer, got " + v.dump());
  long long i = v.get<long long>();
  if (i < lo || i > hi)
    fail(key, "value " + v.dump() + " outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return int(i);
}

bool Params::get_bool(const std::string& key, std::optional<bool> def) const {
  if (!has(key)) {
    if (!def) fail(key, "missing required boolean");
    used_->insert(key);
    return *def;
  }
  const json& v = at(key);
  if (!v.is_boolean()) fail(key, "expected true or false, got " + v.dump());
  return v.get<bool>();
}

std::string Params::get_string(const std::string& key, std::optional<std::string> def) const {
  if (!has(key)) {
    if (!def) fail(key, "missing required string");
    used_->insert(key);
    return *def;
  }
  const json& v = at(key);
  if (!v.is_string()) fail(key, "expected a string, got " + v.dump());
  return v.get<std::string>();
}

Vec3 Params::get_vec3(const std::string& key, std::optional<Vec3> def) const {
  if (!has(key)) {
    if (!def) fail(key, "missing required [x, y, z]");
    used_->insert(key);
    return *def;
  }
  const json& v = at(key);
  if (!v.is_array() || v.size() != 3 || !finite_number(v[0]) || !finite_number(v[1]) || !finite_number(v[2]))
    fail(key, "expected [x, y, z] of finite numbers, got " + v.dump());
  return Vec3(v[0].get<float>(), v[1].get<float>(), v[2].get<float>());
}

Color Params::get_color(const std::string& key, std::optional<Color> def) const {
  if (!has(key)) {
    if (!def) fail(key, "missing required colour");
    used_->insert(key);
    return *def;
  }
  const json& v = at(key);
  Color c;
  if (finite_number(v))
    c = Color(v.get<float>());
  else if (v.is_array() && v.size() == 3 && finite_number(v[0]) && finite_number(v[1]) && finite_number(v[2]))
    c = Color(v[0].get<float>(), v[1].get<float>(), v[2].get<float>());
  else
    fail(key, "expected a number or [r, g, b], got " + v.dump());
  if (c.r < 0.f || c.g < 0.f || c.b < 0.f) fail(key, "colour components must be >= 0");
  return c;
}

const json* Params::get_json(const std::string& key) const {
  if (!has(key)) return nullptr;
  return &at(key);
}

Params Params::child(const std::string& key) const {
  const json& v = at(key);
  if (!v.is_object()) fail(key, "expected an object");
  return Params(v, file_, path_of(key));
}

std::vector<Params> Params::children(const std::string& key) const {
  std::vector<Params> out;
  if (!has(key)) return out;
  const json& v = at(key);
  if (!v.is_array()) fail(key, "expected an array");
  for (size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_object()) throw InputError(file_, path_of(key) + "/" + std::to_string(i), "expected an object");
    out.emplace_back(v[i], file_, path_of(key) + "/" + std::to_string(i));
  }
  return out;
}

std::string closest_key(const std::string& key, const std::set<std::string>& candidates) {
  // Edit distance with transpositions (optimal string alignment: "flim" is one edit from "film"),
  // case-insensitive; a match within a third of the key's length (at least 1, at most 3 edits) is
  // a likely typo.
  auto distance = [](const std::string& a, const std::string& b) {
    auto lower = [](char c) { return std::tolower(static_cast<unsigned char>(c)); };
    const size_t n = a.size(), m = b.size();
    std::vector<size_t> d((n + 1) * (m + 1));
    auto at = [&](size_t i, size_t j) -> size_t& { return d[i * (m + 1) + j]; };
    for (size_t i = 0; i <= n; ++i) at(i, 0) = i;
    for (size_t j = 0; j <= m; ++j) at(0, j) = j;
    for (size_t i = 1; i <= n; ++i)
      for (size_t j = 1; j <= m; ++j) {
        const size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
        at(i, j) = std::min({at(i - 1, j) + 1, at(i, j - 1) + 1, at(i - 1, j - 1) + cost});
        if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) && lower(a[i - 2]) == lower(b[j - 1]))
          at(i, j) = std::min(at(i, j), at(i - 2, j - 2) + 1);
      }
    return at(n, m);
  };
  const size_t limit = std::clamp<size_t>(key.size() / 3, 1, 3);
  std::string best;
  size_t best_d = limit + 1;
  for (const std::string& c : candidates) {
    const size_t d = distance(key, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

void Params::report_unused() const {
  // Each unknown key once per process, however many times the document is parsed.
  static std::mutex mutex;
  static std::set<std::string> reported;
  for (auto it = j_.begin(); it != j_.end(); ++it) {
    if (used_->count(it.key())) continue;
    std::string message = "unknown key '" + it.key() + "' ignored";
    const std::string suggestion = closest_key(it.key(), *used_);
    if (!suggestion.empty()) message += " (did you mean '" + suggestion + "'?)";
    std::string text = format_location(file_, path_of(it.key()), message);
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!reported.insert(text).second) continue;
    }
    log::warn(text);
  }
}

void apply_override(json& doc, const std::string& assignment) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) throw UsageError("--set expects key.path=value, got '" + assignment + "'");
  std::string key = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  json value;
  try {
    value = parse_json(text, "--set " + key);  // nesting and number range limited
  } catch (const InputError&) {
    value = text;  // not JSON: the value is the text itself
  }
  json* node = &doc;
  size_t start = 0;
  while (true) {
    size_t dot = key.find('.', start);
    std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw UsageError("--set: empty component in '" + key + "'");
    json* next = nullptr;
    if (node->is_array()) {
      char* end = nullptr;
      unsigned long idx = std::strtoul(part.c_str(), &end, 10);
      if (*end != '\0' || idx >= node->size())
        throw UsageError("--set: '" + part + "' in '" + key + "' is not an index of an array of " +
                         std::to_string(node->size()));
      next = &(*node)[idx];
    } else {
      if (node->is_null()) *node = json::object();
      if (!node->is_object()) throw UsageError("--set: '" + key + "' goes through a value that is not an object");
      next = &(*node)[part];
    }
    if (dot == std::string::npos) {
      *next = value;
      return;
    }
    node = next;
    start = dot + 1;
  }
}

}  // namespace nytr::scene
