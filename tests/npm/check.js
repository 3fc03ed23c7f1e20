#!/usr/bin/env node
// Independent check of an MCAP file written by tactile::mcap, with other people's readers:
//  - @mcap/core McapStreamReader (every record in order, chunk CRCs validated),
//  - @mcap/core McapIndexedReader (footer, summary CRC, chunk and message indexes),
//  - the data section CRC recomputed here with node's zlib.crc32,
//  - every message decoded with its channel's ros2msg schema by @foxglove/rosmsg (parse) and
//    @foxglove/rosmsg2-serialization (MessageReader).
// Prints one JSON document on stdout; exits 1 with a message on stderr if anything fails.
// Usage: node check.js FILE.mcap [--max-array N]   (typed arrays longer than N print as {length, sha256})
"use strict";
const fs = require("fs");
const zlib = require("zlib");
const crypto = require("crypto");
const { McapStreamReader, McapIndexedReader } = require("@mcap/core");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");
const zstd = require("@foxglove/wasm-zstd");
const lz4 = require("@foxglove/wasm-lz4");

function fail(msg) {
  process.stderr.write(`check.js: ${msg}\n`);
  process.exit(1);
}

function jsonValue(v, maxArray) {
  if (typeof v === "bigint") return v.toString();
  if (ArrayBuffer.isView(v)) {
    if (v.length > maxArray) {
      const bytes = Buffer.from(v.buffer, v.byteOffset, v.byteLength);
      return { length: v.length, sha256: crypto.createHash("sha256").update(bytes).digest("hex") };
    }
    return Array.from(v, (x) => (typeof x === "bigint" ? x.toString() : x));
  }
  if (Array.isArray(v)) return v.map((x) => jsonValue(x, maxArray));
  if (v && typeof v === "object") {
    const o = {};
    for (const [k, x] of Object.entries(v)) o[k] = jsonValue(x, maxArray);
    return o;
  }
  if (typeof v === "number" && !Number.isFinite(v)) return String(v);
  return v;
}

// The data section runs from the start of the file to the Data End record; walk the top-level records.
function dataSectionCrc(buf) {
  let pos = 8;
  while (pos + 9 <= buf.length) {
    const op = buf[pos];
    const len = Number(buf.readBigUInt64LE(pos + 1));
    if (op === 0x0f) {
      const stored = buf.readUInt32LE(pos + 9);
      return { stored, computed: zlib.crc32(buf.subarray(0, pos)) >>> 0 };
    }
    if (pos + 9 + len > buf.length) fail(`record at ${pos} runs past the end of the file`);
    pos += 9 + len;
  }
  fail("no Data End record");
}

async function main() {
  const args = process.argv.slice(2);
  if (args.length < 1) fail("usage: node check.js FILE.mcap [--max-array N]");
  const file = args[0];
  let maxArray = Infinity;
  const i = args.indexOf("--max-array");
  if (i >= 0) maxArray = Number(args[i + 1]);
  await zstd.isLoaded;
  await lz4.isLoaded;
  const decompressHandlers = {
    zstd: (data, size) => zstd.decompress(data, Number(size)),
    lz4: (data, size) => lz4(data, Number(size)),
  };
  const buf = fs.readFileSync(file);

  // 1. Streaming read, CRCs validated.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(new Uint8Array(buf.buffer, buf.byteOffset, buf.byteLength));
  const out = { file, header: null, schemas: [], channels: [], statistics: null, chunkIndexes: 0, messages: [] };
  const schemas = new Map();
  const channels = new Map();
  const readers = new Map();
  let footer = null;
  let dataEnd = null;
  let inSummary = false;
  for (let rec; (rec = stream.nextRecord()); ) {
    switch (rec.type) {
      case "Header":
        out.header = { profile: rec.profile, library: rec.library };
        break;
      case "Schema":
        if (!inSummary && !schemas.has(rec.id)) {
          schemas.set(rec.id, rec);
          out.schemas.push({ id: rec.id, name: rec.name, encoding: rec.encoding });
        }
        break;
      case "Channel":
        if (!inSummary && !channels.has(rec.id)) {
          channels.set(rec.id, rec);
          out.channels.push({
            id: rec.id, schemaId: rec.schemaId, topic: rec.topic, messageEncoding: rec.messageEncoding,
            metadata: Object.fromEntries(rec.metadata),
          });
        }
        break;
      case "Message": {
        const ch = channels.get(rec.channelId);
        if (!ch) fail(`message on unknown channel ${rec.channelId}`);
        const schema = schemas.get(ch.schemaId);
        let data;
        if (ch.messageEncoding === "cdr" && schema && schema.encoding === "ros2msg") {
          let reader = readers.get(ch.schemaId);
          if (!reader) {
            const text = new TextDecoder().decode(schema.data);
            reader = new MessageReader(parse(text, { ros2: true }));
            readers.set(ch.schemaId, reader);
          }
          data = jsonValue(reader.readMessage(rec.data), maxArray);
        } else {
          data = { raw: Buffer.from(rec.data).toString("hex") };
        }
        out.messages.push({
          channelId: rec.channelId, topic: ch.topic, sequence: rec.sequence,
          logTime: rec.logTime.toString(), publishTime: rec.publishTime.toString(),
          size: rec.data.byteLength, data,
        });
        break;
      }
      case "DataEnd":
        dataEnd = rec;
        inSummary = true;
        break;
      case "Statistics":
        out.statistics = jsonValue(
          { ...rec, channelMessageCounts: Object.fromEntries([...rec.channelMessageCounts].map(([k, v]) => [k, v])) },
          Infinity);
        break;
      case "ChunkIndex":
        out.chunkIndexes++;
        break;
      case "Footer":
        footer = rec;
        break;
      default:
        break;
    }
  }
  if (!stream.done()) fail(`stream reader did not reach the end (${stream.bytesRemaining()} bytes left)`);
  if (!footer) fail("no footer");
  if (!dataEnd) fail("no Data End");

  // 2. Data section CRC.
  const crc = dataSectionCrc(buf);
  if (crc.stored === 0) fail("Data End holds no CRC");
  if (crc.stored !== crc.computed) fail(`data section CRC ${crc.computed} != stored ${crc.stored}`);
  out.dataSectionCrc = crc.stored;

  // 3. Indexed read: summary CRC (checked by Initialize), chunk indexes and message indexes.
  const readable = {
    size: async () => BigInt(buf.length),
    read: async (offset, length) => new Uint8Array(buf.buffer, buf.byteOffset + Number(offset), Number(length)),
  };
  const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  if (footer.summaryCrc === 0) fail("footer holds no summary CRC");
  let n = 0;
  let last = -1n;
  for await (const m of indexed.readMessages({ validateCrcs: true })) {
    if (m.logTime < last) fail("indexed messages out of log-time order");
    last = m.logTime;
    n++;
  }
  if (n !== out.messages.length) fail(`indexed reader found ${n} messages, stream reader ${out.messages.length}`);
  if (!indexed.statistics) fail("no statistics in the summary");
  if (Number(indexed.statistics.messageCount) !== n) fail(`statistics say ${indexed.statistics.messageCount} messages, found ${n}`);
  out.indexedMessages = n;
  out.summaryCrc = footer.summaryCrc;
  process.stdout.write(JSON.stringify(out) + "\n");
}

main().catch((e) => fail(e && e.stack ? e.stack : String(e)));
