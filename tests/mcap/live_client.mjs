// A Foxglove WebSocket client (npm @foxglove/ws-protocol, the library
// Foxglove's own connection is built on) watching an sbw run's live view:
// it subscribes to every advertised channel, decodes each message with the
// advertised IDL schema (@foxglove/omgidl-*), and when the server closes at
// the end of the run, compares every received sample with the run's
// recording.csv row of its step, bit for bit. Exits 1 on any difference, a
// missing channel, or too few samples; prints what it got.
//
// Usage: node live_client.mjs ws://HOST:PORT RUN_DIR EXPECTED_CHANNELS MIN_STEPS
import { existsSync } from "node:fs";
import net from "node:net";
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;  // a CommonJS package
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { columnOf, flatten, readCsv } from "./sbw_columns.mjs";

const [url, runDir, expectedChannels, minSteps] = process.argv.slice(2);
const fail = (message) => {
  console.error(`FAIL: ${message}`);
  process.exit(1);
};
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// The server comes up when the run's recorder is built: wait (15 s at most)
// until its port accepts, then open the WebSocket and hand it to the client
// at once, so that no event (serverInfo, advertise) comes before its listeners.
async function waitForPort(host, port) {
  for (let attempt = 0; attempt < 150; attempt++) {
    const open = await new Promise((resolve) => {
      const socket = net.connect(port, host);
      socket.once("connect", () => { socket.destroy(); resolve(true); });
      socket.once("error", () => resolve(false));
    });
    if (open) return;
    await sleep(100);
  }
  fail(`no live view at ${url} within 15 s`);
}

const { hostname, port } = new URL(url);
await waitForPort(hostname, Number(port));
const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
ws.on("error", (e) => fail(`WebSocket: ${e.message}`));
let serverName = "";
const channels = new Map();       // subscription id -> {topic, decode, json}
const received = [];              // {topic, json, step, fields}
client.on("serverInfo", (info) => { serverName = info.name; });
client.on("advertise", (advertised) => {
  for (const c of advertised) {
    let decode;
    if (c.encoding === "cdr") {
      if (c.schemaEncoding !== "omgidl") fail(`${c.topic}: schema encoding ${c.schemaEncoding}`);
      const reader = new MessageReader(c.schemaName, parseIDL(c.schema));
      decode = (data) => reader.readMessage(data);
    } else if (c.encoding === "json") {
      decode = (data) => JSON.parse(new TextDecoder().decode(data));
    } else {
      fail(`${c.topic}: encoding ${c.encoding}`);
    }
    const id = client.subscribe(c.id);
    channels.set(id, { topic: c.topic, decode, json: c.encoding === "json" });
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const ch = channels.get(subscriptionId);
  if (!ch) fail(`a message for unknown subscription ${subscriptionId}`);
  const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  const sample = ch.decode(bytes);
  // The step: the header's for a topic; the timestamp (t_k in ns, 1 ms steps... any period) otherwise.
  received.push({ topic: ch.topic, json: ch.json, sample, timestamp });
});
await new Promise((resolve) => ws.once("close", resolve));

// The run writes its summary after the recorder has closed: wait for it.
for (let i = 0; i < 300 && !existsSync(`${runDir}/summary.json`); i++) await sleep(100);
const csv = readCsv(`${runDir}/recording.csv`);
const topics = [...channels.values()].map((c) => c.topic);
if (topics.length !== Number(expectedChannels))
  fail(`${topics.length} channels advertised (${topics.join(", ")}), expected ${expectedChannels}`);
// Which field names two recorded topics share, from the first sample of each.
const uses = new Map();
for (const topic of topics.filter((t) => !t.endsWith(".delivered") && t !== "faults")) {
  const first = received.find((r) => r.topic === topic);
  if (!first) fail(`no sample received on ${topic}`);
  for (const [f] of flatten(first.sample)) uses.set(f, (uses.get(f) ?? 0) + 1);
}
const periodNs = BigInt(Math.round(csv.rows[1][0] * 1e9 - csv.rows[0][0] * 1e9));
const steps = new Set();
let compared = 0;
for (const r of received) {
  const step = r.json ? Number(r.timestamp / periodNs) : Number(r.sample.header.step);
  const row = csv.rows[step];
  if (!row) fail(`${r.topic}: a sample of step ${step}, the recording has ${csv.rows.length} rows`);
  steps.add(step);
  const fields = r.json ? Object.entries(r.sample) : flatten(r.sample);
  for (const [field, value] of fields) {
    const i = csv.index.get(columnOf(r.topic, field, r.json, uses));
    if (i === undefined) continue;  // a field the CSV does not keep (e.g. n_states)
    if (!Object.is(row[i], value)) fail(`${r.topic}.${field} at step ${step}: live ${value}, recording ${row[i]}`);
    compared++;
  }
}
if (steps.size < Number(minSteps)) fail(`samples of only ${steps.size} steps, expected at least ${minSteps}`);
console.log(`live ok: '${serverName}' advertised ${topics.length} channels (${topics.join(", ")}); ` +
  `${received.length} samples of ${steps.size} steps, ${compared} values equal to the recording`);
