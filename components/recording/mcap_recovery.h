#pragma once
// Gives a cut MCAP recording its summary back. A recording that a full disk
// or a SIGKILL ended holds whole chunks but no summary (McapWriter cuts it
// back to its last complete chunk), so Foxglove's and @mcap/core's indexed
// readers cannot open it; stream readers can. Recovery reads every message
// of the cut file and writes them again with McapWriter - the same schemas,
// channels (ids included), compression and indexes, chunks ending only
// between steps - into a new file with a summary and a footer.
//
// Nothing is lost on failure: the new file is written beside the output
// under a temporary name and renamed over it only when complete.

#include <cstdint>
#include <string>

namespace sbw {

struct McapRecovery {
  uint64_t messages = 0;
  uint16_t channels = 0;
  bool was_complete = false;  // the input already had its summary: nothing was written
  std::string compression;    // "zstd" | "lz4" | "none"
  bool indexed = false;
  bool dropped_partial_record = false;  // the input ended inside a record, which is left out
};

// Reads `cut`, writes the recovered recording to `out` (which may be `cut`
// itself: replaced only once the new file is complete). Throws
// std::runtime_error naming the file on a malformed input or a failed write.
McapRecovery recover_mcap(const std::string& cut, const std::string& out);

}  // namespace sbw
