#pragma once
// Process helpers for multi-process tests: start a command, find processes
// by their command line, wait with a deadline.

#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace sbw::testing {

// Starts argv[0] with arguments, stdout/stderr to `log_file`. Returns the pid.
pid_t start_process(const std::vector<std::string>& argv, const std::string& log_file);
// Waits up to `timeout_s`; returns the wait status, or -1 on timeout (the process is then killed).
int wait_process(pid_t pid, double timeout_s);
// Waits (at most `timeout_s`) until `path` exists and holds more than `bytes`
// (a launch under way: its recording or a process's log has grown).
void wait_for_file(const std::string& path, std::uintmax_t bytes, double timeout_s);
// Pids of processes whose command line contains every one of `parts` (as whole arguments).
std::vector<pid_t> find_processes(const std::vector<std::string>& parts);
// The same, without the processes that another of them forked: a recorder's
// guard (recording/row_boundary_guard.h) has its process's command line.
std::vector<pid_t> find_processes_not_forked(const std::vector<std::string>& parts);
// Fast DDS shared-memory port files in /dev/shm that belong to DDS domain
// `domain` (ports 7400 + 250 d + [0, 250)). Segment files carry random names
// and cannot be told apart between concurrent tests, so tests check ports.
std::vector<std::string> dds_shm_port_files(int domain);

}  // namespace sbw::testing
