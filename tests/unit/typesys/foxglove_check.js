#!/usr/bin/env node
// Independent check of typesys output with other people's code: every ros2msg schema is parsed by
// @foxglove/rosmsg (ROS 2 mode) and every CDR sample decoded by @foxglove/rosmsg2-serialization's
// MessageReader; the decoded value must equal the value typesys encoded.
// Input (written by typesys_foxglove_test): {"types": [{"name", "schema", "fields": [[name, type]...],
//   "samples": [{"cdr": hex, "value": json}]}]}; 64-bit integers beyond 2^53 arrive as strings.
// Needs NODE_PATH pointing at tests/npm/node_modules. Exits 1 with the reason on stderr on a mismatch.
"use strict";
const fs = require("fs");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");

function canonical(v) {
  if (typeof v === "bigint") return v.toString();
  if (ArrayBuffer.isView(v)) return Array.from(v, canonical);
  if (Array.isArray(v)) return v.map(canonical);
  if (v && typeof v === "object") {
    const o = {};
    for (const [k, x] of Object.entries(v)) o[k] = canonical(x);
    return o;
  }
  return v;
}

function equal(a, b, path) {
  if (typeof a === "string" && typeof b === "number") return a === String(b) ? null : path;
  if (typeof a === "number" && typeof b === "string") return String(a) === b ? null : path;
  if (typeof a === "number" && typeof b === "number") return a === b || (isNaN(a) && isNaN(b)) ? null : path;
  if (b === null && typeof a === "number" && !Number.isFinite(a)) return null;
  if (Array.isArray(a) && Array.isArray(b)) {
    if (a.length !== b.length) return `${path} (length ${a.length} vs ${b.length})`;
    for (let i = 0; i < a.length; ++i) {
      const e = equal(a[i], b[i], `${path}[${i}]`);
      if (e) return e;
    }
    return null;
  }
  if (a && b && typeof a === "object" && typeof b === "object") {
    const ka = Object.keys(a), kb = Object.keys(b);
    if (ka.join(",") !== kb.join(",")) return `${path} (members ${ka} vs ${kb})`;
    for (const k of ka) {
      const e = equal(a[k], b[k], path ? `${path}.${k}` : k);
      if (e) return e;
    }
    return null;
  }
  return a === b ? null : path;
}

function main() {
  const input = JSON.parse(fs.readFileSync(process.argv[2], "utf8"));
  let samples = 0;
  for (const t of input.types) {
    let defs;
    try {
      defs = parse(t.schema, { ros2: true });
    } catch (e) {
      throw new Error(`${t.name}: @foxglove/rosmsg cannot parse the schema: ${e.message}\n${t.schema}`);
    }
    const root = defs[0];
    const got = root.definitions.filter((d) => !d.isConstant).map((d) => d.name);
    const want = t.fields.map((f) => f[0]);
    if (got.join(",") !== want.join(","))
      throw new Error(`${t.name}: parsed members ${got} differ from ${want}`);
    for (const d of defs.slice(1)) {
      if (!d.name) throw new Error(`${t.name}: a dependency definition has no name`);
    }
    const reader = new MessageReader(defs);
    for (const s of t.samples) {
      const decoded = canonical(reader.readMessage(Buffer.from(s.cdr, "hex")));
      const where = equal(decoded, s.value, "");
      if (where !== null)
        throw new Error(`${t.name}: decoded value differs at ${where || "(top)"}:\n` +
                        `decoded  ${JSON.stringify(decoded)}\nexpected ${JSON.stringify(s.value)}`);
      ++samples;
    }
  }
  process.stdout.write(`${input.types.length} types, ${samples} samples: all equal\n`);
}

try {
  main();
} catch (e) {
  process.stderr.write(`foxglove_check.js: ${e.message}\n`);
  process.exit(1);
}
