#include "runtime/config_file.h"

#include <fmt/format.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

namespace sbw {
namespace {

// Aliases share nodes, so a small file can stand for billions of them ("a
// billion laughs"): the walk counts what it visits.
constexpr long kMaxConfigNodes = 200000;

void check_node(const YAML::Node& node, const ConfigLocation& where, int depth, long& visited) {
  if (++visited > kMaxConfigNodes)
    throw_config_error(where, fmt::format("more than {} YAML nodes (aliases expanding?)", kMaxConfigNodes));
  if (depth > kMaxConfigDepth) throw_config_error(where, fmt::format("nested deeper than {} levels", kMaxConfigDepth));
  if (node.IsMap()) {
    std::map<std::string, int> seen;  // key -> its line
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string("(a non-scalar key)");
      const int line = it->first.Mark().line + 1;
      const ConfigLocation child = where.child(key, it->second, it->first);
      if (!it->first.IsScalar()) throw_config_error(child, "keys must be plain scalars");
      auto [first, inserted] = seen.emplace(key, line);
      if (!inserted)
        throw_config_error(child, fmt::format("duplicate key '{}' (first at line {})", key, first->second));
      check_node(it->second, child, depth + 1, visited);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) check_node(node[i], where.item(i, node[i]), depth + 1, visited);
  }
}

}  // namespace

std::string read_config_file(const std::string& path, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw ConfigError(fmt::format("{}: cannot open {}: {}", path, what, std::strerror(errno)));
  if (!S_ISREG(st.st_mode)) throw ConfigError(fmt::format("{}: not a regular file (a {} must be one)", path, what));
  if (static_cast<std::size_t>(st.st_size) > kMaxConfigFileBytes)
    throw ConfigError(fmt::format("{}: {} bytes, more than the {} bytes a {} may have", path,
                                  static_cast<long long>(st.st_size), kMaxConfigFileBytes, what));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(fmt::format("{}: cannot open {}: {}", path, what, std::strerror(errno)));
  std::string text(kMaxConfigFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxConfigFileBytes)  // grew since stat
    throw ConfigError(fmt::format("{}: more than the {} bytes a {} may have", path, kMaxConfigFileBytes, what));
  return text;
}

YAML::Node load_config_yaml(const std::string& text, const ConfigLocation& root) {
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    ConfigLocation at = root;
    at.line = e.mark.line + 1;
    // yaml-cpp says "bad file" when its own recursion limit is hit.
    throw_config_error(at, e.msg == "bad file"
                               ? fmt::format("YAML nested too deeply to be read (at most {} levels)", kMaxConfigDepth)
                               : "YAML syntax error: " + e.msg);
  }
  long visited = 0;
  check_node(doc, root, 0, visited);
  return doc;
}

}  // namespace sbw
