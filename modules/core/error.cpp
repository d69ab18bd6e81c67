#include "core/error.h"

namespace nytr {

std::string format_location(const std::string& file, const std::string& where, const std::string& message) {
  std::string s = file;
  if (!where.empty()) s += (s.empty() ? "" : ":") + where;
  if (!s.empty()) s += ": ";
  return s + message;
}

}  // namespace nytr
