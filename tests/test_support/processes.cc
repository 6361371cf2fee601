#include "test_support/processes.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace sbw::testing {

void wait_for_file(const std::string& path, std::uintmax_t bytes, double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  std::error_code ec;
  while (std::chrono::steady_clock::now() < until &&
         !(std::filesystem::exists(path, ec) && std::filesystem::file_size(path, ec) > bytes))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
}

pid_t start_process(const std::vector<std::string>& argv, const std::string& log_file) {
  pid_t pid = fork();
  if (pid == 0) {
    int fd = open(log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  return pid;
}

int wait_process(pid_t pid, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return status;
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::vector<pid_t> find_processes(const std::vector<std::string>& parts) {
  std::vector<pid_t> out;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || !std::all_of(name.begin(), name.end(), ::isdigit)) continue;
    std::ifstream in(entry.path() / "cmdline", std::ios::binary);
    std::string cmdline((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::vector<std::string> args;
    std::stringstream ss(cmdline);
    std::string a;
    while (std::getline(ss, a, '\0')) args.push_back(a);
    bool all = true;
    for (const std::string& p : parts) all &= std::find(args.begin(), args.end(), p) != args.end();
    if (all && !args.empty()) out.push_back(static_cast<pid_t>(std::stol(name)));
  }
  return out;
}

namespace {

// The parent of process `pid` (field 4 of /proc/PID/stat), or -1.
pid_t parent_of(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t close = text.rfind(')');  // the command name may hold spaces
  if (close == std::string::npos) return -1;
  std::istringstream rest(text.substr(close + 2));
  char state = 0;
  pid_t parent = -1;
  rest >> state >> parent;
  return parent;
}

}  // namespace

std::vector<pid_t> find_processes_not_forked(const std::vector<std::string>& parts) {
  const std::vector<pid_t> all = find_processes(parts);
  std::vector<pid_t> out;
  for (pid_t p : all)
    if (std::find(all.begin(), all.end(), parent_of(p)) == all.end()) out.push_back(p);
  return out;
}

std::vector<std::string> dds_shm_port_files(int domain) {
  std::vector<std::string> out;
  if (!std::filesystem::exists("/dev/shm")) return out;
  const long first = 7400 + 250L * domain, last = first + 250;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm")) {
    const std::string n = e.path().filename().string();
    for (const std::string prefix : {"fastrtps_port", "sem.fastrtps_port"}) {
      if (n.rfind(prefix, 0) != 0) continue;
      const long port = std::strtol(n.c_str() + prefix.size(), nullptr, 10);
      if (port >= first && port < last) out.push_back(n);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace sbw::testing
