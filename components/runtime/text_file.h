#pragma once
// The whole of a small text file - a /proc entry, a process's status file -
// as a string; nullopt if it cannot be opened (a process that has just
// ended, a file not written yet).

#include <fstream>
#include <optional>
#include <sstream>
#include <string>

namespace sbw {

inline std::optional<std::string> read_text_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace sbw
