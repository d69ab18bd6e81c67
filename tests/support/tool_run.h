// tests/support/tool_run.h — running a real tool binary from a test: its exit code, stdout and
// stderr (STYLE.md, "Tests": tool tests run the binaries and expect a clean stderr). Every tool
// test uses this one helper; nytr_test.h adds the integration tests' shorthands on top.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace nytr::test {

struct ToolRun {
  int code = -1;  // the exit status; -1 when the process did not exit (a signal)
  std::string out, err;
};

// `s` as one word for /bin/sh.
inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs `command`, an executable and its arguments as shell words (quote them with shell_quote),
// in the directory `cwd` (empty: the test's), with stdin from /dev/null and both streams captured.
// A run longer than `timeout_s` seconds is killed (exit code 124), so a hang fails the test instead
// of blocking the suite.
inline ToolRun run_command(const std::string& command, const std::string& cwd = "", int timeout_s = 120) {
  std::string templ = (std::filesystem::temp_directory_path() / "nytr-run-XXXXXX").string();
  if (!mkdtemp(templ.data())) throw std::runtime_error("mkdtemp failed");
  const std::string out = templ + "/stdout", err = templ + "/stderr";
  std::string cmd;
  if (!cwd.empty()) cmd += "cd " + shell_quote(cwd) + " && ";
  cmd += "timeout ";
  cmd += std::to_string(timeout_s);
  cmd += ' ';
  cmd += command;
  cmd += " >" + shell_quote(out) + " 2>" + shell_quote(err) + " </dev/null";
  int status = std::system(cmd.c_str());
  auto slurp = [](const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  };
  ToolRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::error_code ec;
  std::filesystem::remove_all(templ, ec);
  return r;
}

// Runs `exe args...`, each argument one word.
inline ToolRun run_tool(const std::string& exe, const std::vector<std::string>& args, int timeout_s = 120) {
  std::string cmd = shell_quote(exe);
  for (const auto& a : args) {
    cmd += ' ';
    cmd += shell_quote(a);
  }
  return run_command(cmd, "", timeout_s);
}

}  // namespace nytr::test
