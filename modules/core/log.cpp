#include "core/log.h"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace nytr::log {
namespace {
std::atomic<int> g_level{int(Level::normal)};
std::atomic<int> g_warnings{0};
std::string g_program = "nytr";
std::mutex g_mutex;

void emit(const char* kind, const std::string& message) {
  std::lock_guard<std::mutex> lock(g_mutex);
  std::fprintf(stderr, "%s: %s%s\n", g_program.c_str(), kind, message.c_str());
  std::fflush(stderr);
}
}  // namespace

void set_level(Level level) { g_level = int(level); }
Level level() { return Level(g_level.load()); }
void set_program(const std::string& name) { g_program = name; }
const std::string& program() { return g_program; }

void warn(const std::string& message) {
  ++g_warnings;
  if (g_level >= int(Level::normal)) emit("warning: ", message);
}
void info(const std::string& message) {
  if (g_level >= int(Level::normal)) emit("", message);
}
void debug(const std::string& message) {
  if (g_level >= int(Level::verbose)) emit("", message);
}
void error(const std::string& message) { emit("error: ", message); }
int warning_count() { return g_warnings; }

}  // namespace nytr::log
