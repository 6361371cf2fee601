#include "recording/mcap_recovery.h"

#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>

#include "recording/mcap_reader.h"
#include "recording/mcap_writer.h"
#include "runtime/atomic_file.h"

namespace sbw {
namespace {

// The schemas and channels of `channels` declared in `writer` under the same
// ids. McapWriter numbers them from 1 in call order, as it did when it wrote
// the file; a file whose ids have gaps (not one of ours) cannot keep them.
void declare(McapWriter& writer, const std::map<uint16_t, McapChannelInfo>& channels, const std::string& path) {
  std::map<uint16_t, const McapChannelInfo*> schemas;  // id -> a channel that carries it
  for (const auto& [id, ch] : channels)
    if (ch.schema_id != 0) schemas.emplace(ch.schema_id, &ch);
  for (const auto& [id, ch] : schemas)
    if (writer.add_schema(ch->schema_name, ch->schema_encoding, ch->schema_data) != id)
      throw std::runtime_error(path + ": its schema ids are not 1, 2, ...; cannot recover them unchanged");
  for (const auto& [id, ch] : channels)
    if (writer.add_channel(ch.schema_id, ch.topic, ch.message_encoding, ch.metadata) != id)
      throw std::runtime_error(path + ": its channel ids are not 1, 2, ...; cannot recover them unchanged");
}

}  // namespace

McapRecovery recover_mcap(const std::string& cut, const std::string& out) {
  McapRecovery report;
  if (mcap_file_is_complete(cut)) {
    report.was_complete = true;
    return report;
  }
  std::map<uint16_t, McapChannelInfo> channels;
  McapStream stream(cut, channels, /*tolerate_cut_tail=*/true);
  McapMessageView m;
  bool any = stream.next(m);
  if (!any && stream.reached_data_end()) {
    report.was_complete = true;
    return report;
  }
  const std::string temporary = out + ".recovering";
  std::unique_ptr<McapWriter> writer;
  try {
    const McapChunkLayout layout = probe_chunk_layout(cut);
    report.compression = layout.compression.empty() ? "none" : layout.compression;
    report.indexed = layout.message_indexes || !layout.chunked;
    writer = std::make_unique<McapWriter>(temporary, McapWriter::compression_of(report.compression), report.indexed);
    declare(*writer, channels, cut);
    report.channels = static_cast<uint16_t>(channels.size());
    uint64_t step_time = 0;
    for (; any; any = stream.next(m)) {
      if (channels.find(m.channel) == channels.end() || m.channel > report.channels)
        throw std::runtime_error(
            cut + ": a message on channel " + std::to_string(m.channel) +
            " that no channel record before the first message declares (not a file of sbw's writer)");
      // A chunk may end only where the log time changes: between steps.
      if (report.messages > 0 && m.log_time != step_time) writer->boundary();
      step_time = m.log_time;
      writer->add_message(m.channel, m.sequence, m.log_time, m.publish_time, m.data, m.size);
      ++report.messages;
      if (writer->failed()) break;
    }
    if (stream.reached_data_end()) {  // complete after all (a summary we do not read)
      writer.reset();
      std::filesystem::remove(temporary);
      report.was_complete = true;
      return report;
    }
    report.dropped_partial_record = stream.cut_tail();
    const std::string error = writer->close();
    if (!error.empty()) throw std::runtime_error(error);
    writer.reset();
    commit_file(temporary, out);
  } catch (...) {
    writer.reset();
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw;
  }
  return report;
}

}  // namespace sbw
