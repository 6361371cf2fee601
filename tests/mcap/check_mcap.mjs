// Reads an sbw MCAP recording with readers the project did not write -
// @mcap/core (indexed and streaming), @foxglove/omgidl-parser and
// @foxglove/omgidl-serialization (decoding CDR with the IDL schema in the
// file) - and compares every value with the CSV recording of the same run.
// Exits 1 on any difference, a column the MCAP file lacks, or a structural
// fault (CRC, index, statistics); prints what it checked.
//
// Usage: node check_mcap.mjs RECORDING.mcap RECORDING.csv
//        node check_mcap.mjs --cut RECORDING.mcap   (a killed run's file: every
//        record whole up to the end, chunk CRCs valid, no footer)
//        node check_mcap.mjs --recovered RECOVERED.mcap CUT.mcap   (what `sbw
//        recover` made of CUT: a complete file - footer, summary, indexes -
//        holding exactly CUT's schemas, channels and messages)
import { readFileSync } from "node:fs";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { decompress as zstdDecompress } from "fzstd";
import lz4 from "lz4js";
import { columnOf, flatten, readCsv } from "./sbw_columns.mjs";

const cutMode = process.argv[2] === "--cut";
const recoveredMode = process.argv[2] === "--recovered";
const [mcapPath, csvPath] = process.argv.slice(cutMode || recoveredMode ? 3 : 2);  // recovered: csvPath is the cut file
if (!mcapPath || (!csvPath && !cutMode)) {
  console.error("usage: node check_mcap.mjs RECORDING.mcap RECORDING.csv | --cut RECORDING.mcap | --recovered RECOVERED.mcap CUT.mcap");
  process.exit(2);
}
const fail = (message) => {
  console.error(`FAIL: ${message}`);
  process.exit(1);
};

const decompressHandlers = {
  zstd: (data, size) => {
    const out = zstdDecompress(data);
    if (BigInt(out.length) !== size) fail(`zstd chunk: ${out.length} bytes, chunk says ${size}`);
    return out;
  },
  lz4: (data) => new Uint8Array(lz4.decompress(data)),
};

const bytes = new Uint8Array(readFileSync(mcapPath));

// 1. The whole file, record by record (validates every chunk CRC and the footer).
const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
stream.append(bytes);
const streamed = [];
let sawFooter = false;
for (let record; (record = stream.nextRecord()); ) {
  if (record.type === "Message") streamed.push(record);
  if (record.type === "Footer") sawFooter = true;
}
if (cutMode) {
  if (sawFooter) fail("a cut file with a footer");
  if (stream.bytesRemaining() !== 0) fail(`${stream.bytesRemaining()} bytes of a partial record at the end`);
  if (streamed.length === 0) fail("no message before the cut");
  console.log(`mcap cut ok: ${streamed.length} messages in whole chunks, nothing partial at the end`);
  process.exit(0);
}
if (!sawFooter || !stream.done()) fail("the stream reader did not reach the footer");

// 2. Through the summary (and the indexes, if the file has them): the same messages.
const readable = {
  size: async () => BigInt(bytes.length),
  read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
};
const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
if (!reader.statistics) fail("no statistics record");
if (reader.statistics.messageCount !== BigInt(streamed.length))
  fail(`statistics count ${reader.statistics.messageCount} messages, the file holds ${streamed.length}`);
const indexed = reader.chunkIndexes.length > 0;
if (indexed) {
  let i = 0;
  for await (const m of reader.readMessages()) {
    const s = streamed[i++];
    if (!s || s.channelId !== m.channelId || s.sequence !== m.sequence || s.logTime !== m.logTime ||
        Buffer.compare(Buffer.from(s.data), Buffer.from(m.data)) !== 0)
      fail(`the indexed reader's message ${i - 1} differs from the stream's`);
  }
  if (i !== streamed.length) fail(`indexed reader read ${i} messages, the stream ${streamed.length}`);
}

if (recoveredMode) {
  if (!indexed) fail("the recovered file has no chunk indexes");
  // The cut file, streamed: the same schemas, channels and messages, in order.
  const cut = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  cut.append(new Uint8Array(readFileSync(csvPath)));
  // Schemas and channels by id (a complete file has them in its summary too).
  const before = { Schema: new Map(), Channel: new Map(), Message: [] };
  for (let record; (record = cut.nextRecord()); ) {
    if (record.type === "Message") before.Message.push(record);
    else if (before[record.type]) before[record.type].set(record.id, record);
  }
  if (before.Message.length !== streamed.length)
    fail(`the recovered file holds ${streamed.length} messages, the cut one ${before.Message.length}`);
  for (let i = 0; i < streamed.length; ++i) {
    const a = before.Message[i], b = streamed[i];
    if (a.channelId !== b.channelId || a.sequence !== b.sequence || a.logTime !== b.logTime ||
        a.publishTime !== b.publishTime || Buffer.compare(Buffer.from(a.data), Buffer.from(b.data)) !== 0)
      fail(`message ${i} differs from the cut file's`);
  }
  for (const s of before.Schema.values()) {
    const r = reader.schemasById.get(s.id);
    if (!r || r.name !== s.name || r.encoding !== s.encoding || Buffer.compare(Buffer.from(r.data), Buffer.from(s.data)) !== 0)
      fail(`schema ${s.id} (${s.name}) differs from the cut file's`);
  }
  for (const c of before.Channel.values()) {
    const r = reader.channelsById.get(c.id);
    if (!r || r.topic !== c.topic || r.schemaId !== c.schemaId || r.messageEncoding !== c.messageEncoding ||
        JSON.stringify([...r.metadata]) !== JSON.stringify([...c.metadata]))
      fail(`channel ${c.id} (${c.topic}) differs from the cut file's`);
  }
  if (reader.channelsById.size !== before.Channel.size) fail("the recovered file has other channels");
  console.log(`mcap recovered ok: ${streamed.length} messages, ${before.Channel.size} channels, ` +
              `${reader.chunkIndexes.length} chunk indexes, read by @mcap/core's indexed reader as in the cut file`);
  process.exit(0);
}

// Decoders from the schemas in the file.
const decoders = new Map();  // channel id -> (bytes) => object
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  if (channel.messageEncoding === "cdr") {
    if (schema.encoding !== "omgidl") fail(`channel ${channel.topic}: schema encoding ${schema.encoding}`);
    const definitions = parseIDL(new TextDecoder().decode(schema.data));
    const message = new MessageReader(schema.name, definitions);
    decoders.set(id, (data) => message.readMessage(data));
  } else if (channel.messageEncoding === "json") {
    decoders.set(id, (data) => JSON.parse(new TextDecoder().decode(data)));
  } else {
    fail(`channel ${channel.topic}: unexpected message encoding ${channel.messageEncoding}`);
  }
}

// The CSV: header and rows as the numbers they read back as.
const { lines, columns, index: columnIndex, rows } = readCsv(csvPath);

// Field names shared by two recorded topics are TOPIC.FIELD in the CSV.
const topicChannels = [...reader.channelsById.values()].filter(
  (c) => c.messageEncoding === "cdr" && !c.topic.endsWith(".delivered"));
const uses = new Map();
const firstMessage = new Map();
for (const m of streamed) if (m.logTime === 0n && !firstMessage.has(m.channelId)) firstMessage.set(m.channelId, m);
for (const c of topicChannels) {
  const m = firstMessage.get(c.id);
  if (!m) fail(`channel ${c.topic} has no message at t = 0`);
  for (const [f] of flatten(decoders.get(c.id)(m.data))) uses.set(f, (uses.get(f) ?? 0) + 1);
}


let compared = 0;
const covered = new Set(["t"]);
const seenDelivered = new Map();  // column -> Set of steps with a message
const onlyInMcap = new Set();
for (const m of streamed) {
  const channel = reader.channelsById.get(m.channelId);
  const step = m.sequence;
  const row = rows[step];
  if (!row) fail(`${channel.topic}: message of step ${step}, the CSV has ${rows.length} rows`);
  if (m.logTime !== m.publishTime) fail(`${channel.topic} step ${step}: log time != publish time`);
  const sample = decoders.get(m.channelId)(m.data);
  if (channel.messageEncoding === "cdr") {
    if (BigInt(sample.header.step) !== BigInt(step)) fail(`${channel.topic}: header step ${sample.header.step} in message ${step}`);
    if (!sample.header.producer) fail(`${channel.topic} step ${step}: no producer`);
  }
  const fields = channel.messageEncoding === "json" ? Object.entries(sample) : flatten(sample);
  for (const [field, value] of fields) {
    const name = columnOf(channel.topic, field, channel.messageEncoding === "json", uses);
    const i = columnIndex.get(name);
    if (i === undefined) {
      // The CSV keeps only the faulted fields of a delivered topic, and only
      // the payload fields runtime/topics.h names (a message carries all).
      if (!channel.topic.endsWith(".delivered")) onlyInMcap.add(`${channel.topic}.${field}`);
      continue;
    }
    if (!Object.is(row[i], value))
      fail(`${name} at step ${step}: MCAP ${value}, CSV ${lines[step + 1].split(",")[i]}`);
    covered.add(name);
    compared++;
    if (channel.topic.endsWith(".delivered")) {
      if (!seenDelivered.has(name)) seenDelivered.set(name, new Set());
      seenDelivered.get(name).add(step);
    }
  }
}
// A delivered column without a message at a step: the sample was dropped, and the CSV says 0 there.
for (const [name, steps] of seenDelivered) {
  const i = columnIndex.get(name);
  rows.forEach((row, step) => {
    if (!steps.has(step) && row[i] !== 0) fail(`${name} at step ${step}: no MCAP message, CSV ${row[i]}`);
  });
}
const missing = columns.filter((c) => !covered.has(c) && !c.includes(".delivered."));
if (missing.length > 0) fail(`CSV columns not in the MCAP file: ${missing.join(", ")}`);
const counts = [...reader.channelsById.values()].map((c) => c.topic).join(", ");
console.log(`mcap ok: ${streamed.length} messages on ${reader.channelsById.size} channels (${counts}), ` +
  `${reader.statistics.chunkCount} chunks, ${indexed ? "indexed (same messages through the index)" : "no index"}, ` +
  `${compared} values equal to the CSV's ${rows.length} rows; fields not in the CSV: ${[...onlyInMcap].join(", ") || "none"}`);
