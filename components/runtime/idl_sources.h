#pragma once
// The OMG IDL text of every topic type the binary carries, for recordings
// that describe their own messages (an MCAP schema is the IDL of its type).
// Each IDL library built by sbw_generate_idl (cmake/FastDdsGen.cmake)
// registers its file's text at static initialisation, from the same object
// file as the types' code, so it is linked whenever the types are.
// Header-only on purpose: the generated libraries sit below the runtime.

#include <cstddef>
#include <string>
#include <vector>

namespace sbw {

struct IdlSource {
  std::string file;  // "sbw_topics.idl"
  std::string text;
};

inline std::vector<IdlSource>& idl_sources() {
  static std::vector<IdlSource> sources;
  return sources;
}

inline bool register_idl_source(const char* file, const char* text) {
  idl_sources().push_back({file, text});
  return true;
}

namespace detail {
inline const IdlSource* idl_file(const std::string& file) {
  for (const IdlSource& s : idl_sources())
    if (s.file == file) return &s;
  return nullptr;
}

// `text` without its #include lines, after the text of the files it includes
// (each once): one self-contained IDL document, as schema readers want it.
inline void append_with_includes(const IdlSource& source, std::vector<std::string>& done, std::string& out) {
  for (const std::string& d : done)
    if (d == source.file) return;
  done.push_back(source.file);
  std::string own;
  std::size_t at = 0;
  while (at < source.text.size()) {
    std::size_t end = source.text.find('\n', at);
    if (end == std::string::npos) end = source.text.size();
    const std::string line = source.text.substr(at, end - at);
    if (line.rfind("#include", 0) == 0) {
      const std::size_t open = line.find_first_of("\"<");
      const std::size_t close = line.find_last_of("\">");
      if (open != std::string::npos && close > open) {
        std::string name = line.substr(open + 1, close - open - 1);
        if (const std::size_t slash = name.find_last_of('/'); slash != std::string::npos) name = name.substr(slash + 1);
        if (const IdlSource* inc = idl_file(name)) append_with_includes(*inc, done, out);
      }
    } else {
      own += line;
      own += '\n';
    }
    at = end + 1;
  }
  out += own;
}
}  // namespace detail

// The self-contained IDL document that defines `idl_name` ("sbw::msg::Measurement"),
// or "" if no registered file defines it.
inline std::string idl_schema_for(const std::string& idl_name) {
  const std::size_t sep = idl_name.rfind("::");
  const std::string type = sep == std::string::npos ? idl_name : idl_name.substr(sep + 2);
  const std::string module = idl_name.substr(0, idl_name.find("::"));
  for (const IdlSource& s : idl_sources()) {
    if (s.text.find("module " + module) == std::string::npos) continue;
    for (const char* after : {" {", "{", "\n{"})
      if (s.text.find("struct " + type + after) != std::string::npos) {
        std::vector<std::string> done;
        std::string out;
        detail::append_with_includes(s, done, out);
        return out;
      }
  }
  return "";
}

}  // namespace sbw
