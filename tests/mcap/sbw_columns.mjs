// How sbw names recording.csv columns (components/recorder/recorder.h), for
// comparing decoded messages with the CSV: payload fields flattened (arrays
// as NAME_1..NAME_n, booleans as 0/1), the header left out; a field name two
// recorded topics share is TOPIC.FIELD; delivered topics TOPIC.delivered.FIELD.
import { readFileSync } from "node:fs";

export function flatten(sample) {
  const out = [];
  for (const [name, value] of Object.entries(sample)) {
    if (name === "header") continue;
    if (ArrayBuffer.isView(value) || Array.isArray(value))
      Array.from(value).forEach((v, i) => out.push([`${name}_${i + 1}`, Number(v)]));
    else out.push([name, typeof value === "boolean" ? (value ? 1 : 0) : Number(value)]);
  }
  return out;
}

// uses: Map field -> number of recorded (non-delivered) topics that have it.
export function columnOf(topic, field, isJson, uses) {
  if (topic.endsWith(".delivered")) return `${topic}.${field}`;
  if (isJson) return field;
  return uses.get(field) > 1 ? `${topic}.${field}` : field;
}

export function readCsv(path) {
  const lines = readFileSync(path, "utf8").split("\n").filter((l) => l.length > 0);
  const columns = lines[0].split(",");
  return {
    lines,
    columns,
    index: new Map(columns.map((c, i) => [c, i])),
    rows: lines.slice(1).map((l) => l.split(",").map(Number)),
  };
}
