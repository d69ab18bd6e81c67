#include "idiff_tool.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <ostream>
#include <set>

#include "core/error.h"
#include "core/log.h"

namespace nytr::tools {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRelEpsilon = 0.01;  // keeps the relative error finite where the reference is black

// Accumulates the error statistics of one channel over value pairs (a, reference b).
struct Accumulator {
  double sum_sq = 0, sum_abs = 0, sum_rel = 0, max_abs = 0;
  size_t n = 0, nonfinite = 0;
  void add(double a, double b) {
    ++n;
    if (a == b || (std::isnan(a) && std::isnan(b))) return;
    if (!std::isfinite(a) || !std::isfinite(b)) {
      ++nonfinite;
      return;
    }
    double d = a - b, d2 = d * d;
    sum_sq += d2;
    sum_abs += std::abs(d);
    sum_rel += d2 / (b * b + kRelEpsilon);
    max_abs = std::max(max_abs, std::abs(d));
  }
  ChannelStats stats(const std::string& name) const {
    ChannelStats s;
    s.name = name;
    s.nonfinite = nonfinite;
    if (nonfinite) {
      s.rmse = s.mae = s.max_error = s.rel_mse = kInf;
    } else if (n) {
      s.rmse = std::sqrt(sum_sq / double(n));
      s.mae = sum_abs / double(n);
      s.max_error = max_abs;
      s.rel_mse = sum_rel / double(n);
    }
    return s;
  }
};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::string number(double v) {
  if (std::isinf(v)) return "inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6e", v);
  return buf;
}

}  // namespace

std::vector<ChannelStats> compare(const film::ExrImage& a, const std::string& a_name, const film::ExrImage& b,
                                  const std::string& b_name, const std::vector<std::string>& channels) {
  if (a.width != b.width || a.height != b.height)
    throw InputError(b_name, "",
                     "image size " + std::to_string(b.width) + "x" + std::to_string(b.height) + " differs from " +
                         a_name + "'s " + std::to_string(a.width) + "x" + std::to_string(a.height));
  std::vector<std::string> names = channels;
  if (names.empty()) {
    std::vector<std::string> only_a, only_b;
    for (const auto& [name, v] : a.channels) (b.channels.count(name) ? names : only_a).push_back(name);
    for (const auto& [name, v] : b.channels)
      if (!a.channels.count(name)) only_b.push_back(name);
    if (!only_a.empty()) log::warn("channels only in " + a_name + " (not compared): " + join(only_a));
    if (!only_b.empty()) log::warn("channels only in " + b_name + " (not compared): " + join(only_b));
    if (names.empty()) throw InputError(b_name, "", "no channel in common with " + a_name);
  }
  std::set<std::string> seen;
  std::vector<ChannelStats> out;
  for (const auto& name : names) {
    if (!seen.insert(name).second) continue;
    for (const auto& [img, file] : {std::pair{&a, &a_name}, std::pair{&b, &b_name}})
      if (!img->channels.count(name)) {
        std::vector<std::string> have;
        for (const auto& [n, v] : img->channels) have.push_back(n);
        throw InputError(*file, "", "no channel '" + name + "' (has: " + join(have) + ")");
      }
    Accumulator acc;
    auto ua = a.uint_channels.find(name), ub = b.uint_channels.find(name);
    if (ua != a.uint_channels.end() && ub != b.uint_channels.end()) {
      // Ids above 2^24 are not exact as float; compare the integers themselves.
      for (size_t i = 0; i < ua->second.size(); ++i) acc.add(double(ua->second[i]), double(ub->second[i]));
    } else {
      const auto& va = a.channels.at(name);
      const auto& vb = b.channels.at(name);
      for (size_t i = 0; i < va.size(); ++i) acc.add(double(va[i]), double(vb[i]));
    }
    out.push_back(acc.stats(name));
  }
  return out;
}

int run_idiff(const IdiffCommand& o, std::ostream& out) {
  film::ExrImage a = film::read_exr(o.a);
  film::ExrImage b = film::read_exr(o.b);
  std::vector<ChannelStats> stats = compare(a, o.a, b, o.b, o.channels);

  size_t width = 7;
  for (const auto& s : stats) width = std::max(width, s.name.size());
  auto pad = [&](const std::string& s, size_t w) { return s + std::string(w > s.size() ? w - s.size() : 0, ' '); };
  out << pad("channel", width) << "  " << pad("RMSE", 12) << "  " << pad("MAE", 12) << "  " << pad("max", 12) << "  "
      << "relMSE\n";
  std::vector<std::string> failed;
  for (const auto& s : stats) {
    out << pad(s.name, width) << "  " << pad(number(s.rmse), 12) << "  " << pad(number(s.mae), 12) << "  "
        << pad(number(s.max_error), 12) << "  " << number(s.rel_mse);
    if (s.nonfinite) out << "  (" << s.nonfinite << " non-finite)";
    out << "\n";
    if (o.fail_rmse && !(s.rmse <= *o.fail_rmse)) failed.push_back(s.name);
  }
  if (!o.fail_rmse) return 0;
  if (failed.empty()) {
    out << "PASS: RMSE <= " << number(*o.fail_rmse) << " in all " << stats.size() << " channels\n";
    return 0;
  }
  out << "FAIL: RMSE > " << number(*o.fail_rmse) << " in " << failed.size() << " of " << stats.size()
      << " channels: " << join(failed) << "\n";
  return 1;
}

}  // namespace nytr::tools
