#include "core/json.h"

#include <algorithm>

#include "core/error.h"
#include "core/file.h"

namespace nytr {

std::string text_position(const std::string& text, size_t offset) {
  size_t line = 1, col = 1;
  for (size_t i = 0; i < std::min(text.size(), offset); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

namespace {

// The offset of the first character outside strings (and not a quote) for which `stop(i)` is true,
// or npos. The scan does not care about validity (the parser reports that).
template <class Stop>
size_t find_outside_strings(const std::string& text, Stop stop) {
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (stop(i)) {
      return i;
    }
  }
  return std::string::npos;
}

}  // namespace

size_t json_depth_exceeded_at(const std::string& text, int max_depth) {
  int depth = 0;
  return find_outside_strings(text, [&](size_t i) {
    const char c = text[i];
    if (c == '[' || c == '{') return ++depth > max_depth;
    if ((c == ']' || c == '}') && depth > 0) --depth;
    return false;
  });
}

namespace {

// The message of a nlohmann exception without its "[json.exception.parse_error.101] " prefix.
std::string library_text(const std::string& what) {
  auto pos = what.find("] ");
  return pos == std::string::npos ? what : what.substr(pos + 2);
}

// Offset of the first number token spelled `number` outside strings ("1e400" in a name does not
// count), or npos.
size_t number_token_at(const std::string& text, const std::string& number) {
  auto token_char = [](char c) {
    return (c >= '0' && c <= '9') || c == '.' || c == 'e' || c == 'E' || c == '+' || c == '-';
  };
  return find_outside_strings(text, [&](size_t i) {
    return text.compare(i, number.size(), number) == 0 && (i == 0 || !token_char(text[i - 1])) &&
           (i + number.size() == text.size() || !token_char(text[i + number.size()]));
  });
}

}  // namespace

nlohmann::json parse_json(const std::string& text, const std::string& file, int max_depth) {
  size_t deep = json_depth_exceeded_at(text, max_depth);
  if (deep != std::string::npos)
    throw InputError(file, text_position(text, deep),
                     "JSON nested deeper than " + std::to_string(max_depth) + " arrays and objects");
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(file, text_position(text, e.byte > 0 ? e.byte - 1 : 0), "invalid JSON: " + library_text(e.what()));
  } catch (const nlohmann::json::out_of_range& e) {
    // "number overflow parsing '1e400'": find the number to name its place.
    std::string what = library_text(e.what());
    std::string where;
    auto q1 = what.find('\''), q2 = what.rfind('\'');
    if (q1 != std::string::npos && q2 > q1) {
      size_t at = number_token_at(text, what.substr(q1 + 1, q2 - q1 - 1));
      if (at != std::string::npos) where = text_position(text, at);
    }
    throw InputError(file, where, "number out of range (beyond double precision's ±1.8e308): " + what);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file, "", "invalid JSON: " + library_text(e.what()));
  }
}

nlohmann::json read_json_file(const std::string& path, int max_depth) {
  return parse_json(read_file_text(path, kMaxJsonBytes), path, max_depth);
}

}  // namespace nytr
