// Runs one measurement in a forked child so that its peak resident memory
// (getrusage of the child) is its own, for the JSON-writing bench programs.
#pragma once

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace thirdeye::bench {

// Resident size of this process, KiB.
inline long ResidentKiB() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

// Calls `run` in a child and returns its record plus "peak_rss_kib" (the
// child's peak) and, when the record holds "rss_before_match_kib" (the
// child's ResidentKiB() just before the measured call), "match_peak_mib".
// An exception in the child becomes {"error": message}.
inline nlohmann::json RunForked(const std::function<nlohmann::json()>& run) {
  int fd[2];
  if (pipe(fd) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    close(fd[0]);
    std::string text;
    try {
      text = run().dump();
    } catch (const std::exception& e) {
      text = nlohmann::json{{"error", e.what()}}.dump();
    }
    const ssize_t written = write(fd[1], text.data(), text.size());
    _exit(written == static_cast<ssize_t>(text.size()) ? 0 : 1);
  }
  close(fd[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = read(fd[0], buf, sizeof buf)) > 0;) text.append(buf, n);
  close(fd[0]);
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  nlohmann::json j = text.empty() ? nlohmann::json{{"error", "child produced no output"}}
                                  : nlohmann::json::parse(text);
  j["peak_rss_kib"] = usage.ru_maxrss;
  if (j.contains("rss_before_match_kib"))
    j["match_peak_mib"] = (usage.ru_maxrss - j["rss_before_match_kib"].get<long>()) / 1024.0;
  return j;
}

}  // namespace thirdeye::bench
