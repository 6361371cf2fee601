// libFuzzer target of the MCAP reader (scripts/fuzz.sh): any bytes, read as
// a recording by `sbw replay` and `sbw recover` would read it - strictly,
// and tolerating a cut tail - and probed for its chunk layout. A
// std::runtime_error naming the file is the expected answer to bad input;
// anything else - another exception, a crash, a sanitizer report, a hang, an
// allocation beyond the limit - is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>

#include "recording/mcap_reader.h"

namespace {

const std::string& input_path() {  // one file per fuzzing process, rewritten for every input
  static const std::string path = "/tmp/sbw_fuzz_mcap_" + std::to_string(::getpid()) + ".mcap";
  return path;
}

void read_all(bool tolerate_cut_tail) {
  std::map<uint16_t, sbw::McapChannelInfo> channels;
  try {
    sbw::McapStream stream(input_path(), channels, tolerate_cut_tail);
    sbw::McapMessageView m;
    std::size_t bytes = 0;
    while (stream.next(m)) bytes += m.size;
    (void)bytes;
  } catch (const std::runtime_error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  {
    std::ofstream out(input_path(), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  read_all(false);
  read_all(true);
  try {
    sbw::probe_chunk_layout(input_path());
  } catch (const std::runtime_error&) {
  }
  return 0;
}
