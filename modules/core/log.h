// core/log.h — messages on stderr with a process-wide verbosity (-q / -v). stdout stays clean.
#pragma once

#include <string>

namespace nytr::log {

enum class Level { quiet = 0, normal = 1, verbose = 2 };
void set_level(Level level);
Level level();
// Name printed before every message ("nytr-render: warning: ...").
void set_program(const std::string& name);
const std::string& program();

void warn(const std::string& message);   // shown unless quiet
void info(const std::string& message);   // shown unless quiet
void debug(const std::string& message);  // shown when verbose
void error(const std::string& message);  // always shown
// Number of warnings so far (tests check that a clean run warns about nothing).
int warning_count();

}  // namespace nytr::log
