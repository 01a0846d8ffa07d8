// mcap_check.mjs - reads an MCAP file with @mcap/core, a reader no one here
// wrote, and prints what it found as one JSON object on stdout; the Python
// tests (tests/integration/test_mcap_record.py) judge it.
//
//   node mcap_check.mjs indexed FILE [--dump DIR]   McapIndexedReader: footer,
//       summary (its CRC checked by the reader), chunk and message indexes,
//       every message read through the index with chunk CRCs validated; the
//       data-section CRC of the DataEnd record checked here
//   node mcap_check.mjs stream FILE                 McapStreamReader from the
//       first byte on, as a file cut short by a killed writer must be read
//
// Per topic: messages, keys that are not the schema's properties (in order),
// log times that go backwards, sequence != seq mod 2^32; PlantState: seq gaps,
// plant time going backwards, first and last seq / time / log time;
// SafetyEvents; the last ServerStatus. --dump DIR writes one JSON-lines file
// per topic, each line {"log_time", "publish_time", "sequence", "data"} with
// data the message's own JSON text (for exact 64-bit integers in Python).
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { crc32 } from "@foxglove/crc";
import { decompress } from "fzstd";
import { open, readFile, mkdir, writeFile } from "node:fs/promises";
import path from "node:path";

const decompressHandlers = {
  zstd: (data, size) => decompress(data, new Uint8Array(Number(size))),
};
const text = new TextDecoder();

class Tally {
  constructor() {
    this.topics = {};
    this.events = [];
    this.lastStatus = null;
    this.dump = {};
  }

  topic(name, schemaProps) {
    if (!this.topics[name]) {
      this.topics[name] = {
        messages: 0, key_mismatches: 0, log_backwards: 0, sequence_mismatches: 0,
        first_log: null, last_log: null, props: schemaProps,
      };
    }
    return this.topics[name];
  }

  message(topicName, schemaProps, msg) {
    const t = this.topic(topicName, schemaProps);
    const raw = text.decode(msg.data);
    const data = JSON.parse(raw);
    t.messages++;
    const log = msg.logTime;
    if (t.last_log !== null && log < BigInt(t.last_log)) t.log_backwards++;
    if (t.first_log === null) t.first_log = log.toString();
    t.last_log = log.toString();
    if (schemaProps && Object.keys(data).join(",") !== schemaProps.join(",")) t.key_mismatches++;
    // seq below 2^53 only: JSON.parse rounds larger integers
    if (typeof data.seq === "number" && Number.isSafeInteger(data.seq) &&
        msg.sequence !== data.seq % 4294967296) t.sequence_mismatches++;
    if (topicName === "pamhil_PlantState") this.plant(t, data, log);
    if (topicName === "pamhil_SafetyEvent") {
      this.events.push({ period: data.period, cause: data.cause, from_state: data.from_state,
        to_state: data.to_state, t_sim_s: data.t_sim_s, t_mono_ns: data.t_mono_ns,
        log_time: log.toString() });
    }
    if (topicName === "pamhil_ServerStatus") this.lastStatus = data;
    if (this.dump[topicName]) {
      this.dump[topicName].push(JSON.stringify({ log_time: log.toString(),
        publish_time: msg.publishTime.toString(), sequence: msg.sequence }).slice(0, -1) +
        `,"data":${raw}}`);
    }
  }

  plant(t, d, log) {
    if (t.first_seq === undefined) {
      Object.assign(t, { first_seq: d.seq, seq_gaps: 0, t_sim_backwards: 0,
        first_t_sim_s: d.t_sim_s, publish_is_t_mono: 0 });
    } else {
      if (d.seq !== t.last_seq + 1) t.seq_gaps++;
      if (d.t_sim_s < t.last_t_sim_s) t.t_sim_backwards++;
    }
    t.last_seq = d.seq;
    t.last_t_sim_s = d.t_sim_s;
    if (BigInt(d.t_mono_ns) === log) t.publish_is_t_mono++;
  }
}

function schemaProps(schemasById, channel) {
  const s = schemasById.get(channel.schemaId);
  if (!s || s.encoding !== "jsonschema") return null;
  return Object.keys(JSON.parse(text.decode(s.data)).properties);
}

async function indexed(file, dumpDir) {
  const fh = await open(file, "r");
  const size = BigInt((await fh.stat()).size);
  const readable = {
    size: async () => size,
    read: async (offset, length) => {
      const buf = new Uint8Array(Number(length));
      await fh.read(buf, 0, Number(length), Number(offset));
      return buf;
    },
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const out = { reader: "indexed", library: reader.header.library, profile: reader.header.profile };
  out.schemas = [...reader.schemasById.values()].map((s) => ({
    id: s.id, name: s.name, encoding: s.encoding, schema: JSON.parse(text.decode(s.data)),
  }));
  out.channels = [...reader.channelsById.values()].map((c) => ({
    id: c.id, topic: c.topic, schema_id: c.schemaId, message_encoding: c.messageEncoding,
    metadata: Object.fromEntries(c.metadata),
  }));
  const st = reader.statistics;
  out.statistics = st && {
    message_count: Number(st.messageCount), chunk_count: st.chunkCount,
    message_start_time: st.messageStartTime.toString(), message_end_time: st.messageEndTime.toString(),
    channel_message_counts: Object.fromEntries([...st.channelMessageCounts].map(
      ([id, n]) => [reader.channelsById.get(id)?.topic ?? String(id), Number(n)])),
  };
  out.chunk_indexes = reader.chunkIndexes.length;
  out.metadata = [];
  for await (const m of reader.readMetadata()) out.metadata.push({ name: m.name, metadata: Object.fromEntries(m.metadata) });
  // the DataEnd's CRC of every byte before it
  if (reader.dataSectionCrc !== undefined) {
    const data = await readable.read(0n, reader.dataEndOffset);
    out.data_section_crc_ok = crc32(data) === reader.dataSectionCrc;
  }
  const tally = new Tally();
  if (dumpDir) for (const c of reader.channelsById.values()) tally.dump[c.topic] = [];
  for await (const msg of reader.readMessages({ validateCrcs: true })) {
    const c = reader.channelsById.get(msg.channelId);
    tally.message(c.topic, schemaProps(reader.schemasById, c), msg);
  }
  await fh.close();
  return finish(out, tally, dumpDir);
}

async function stream(file) {
  const bytes = await readFile(file);
  const reader = new McapStreamReader({ decompressHandlers, includeChunks: true, validateCrcs: true });
  const out = { reader: "stream", records: {}, error: null };
  const schemas = new Map();
  const channels = new Map();
  const tally = new Tally();
  try {
    for (let at = 0; at < bytes.length; at += 1 << 20) {
      reader.append(bytes.subarray(at, Math.min(bytes.length, at + (1 << 20))));
      for (let r; (r = reader.nextRecord());) {
        out.records[r.type] = (out.records[r.type] ?? 0) + 1;
        if (r.type === "Schema") schemas.set(r.id, r);
        if (r.type === "Channel") channels.set(r.id, r);
        if (r.type === "Message") {
          const c = channels.get(r.channelId);
          tally.message(c.topic, schemaProps(schemas, c), r);
        }
      }
    }
  } catch (e) {
    out.error = String(e && e.message ? e.message : e);
  }
  out.done = reader.done();
  out.bytes_remaining = reader.bytesRemaining();
  out.file_bytes = bytes.length;
  return finish(out, tally, null);
}

async function finish(out, tally, dumpDir) {
  for (const t of Object.values(tally.topics)) delete t.props;
  out.topics = tally.topics;
  out.events = tally.events;
  out.last_status = tally.lastStatus;
  if (dumpDir) {
    await mkdir(dumpDir, { recursive: true });
    for (const [topic, lines] of Object.entries(tally.dump)) {
      await writeFile(path.join(dumpDir, `${topic}.jsonl`), lines.join("\n") + (lines.length ? "\n" : ""));
    }
  }
  return out;
}

const [mode, file, ...rest] = process.argv.slice(2);
const dumpAt = rest.indexOf("--dump");
const dumpDir = dumpAt >= 0 ? rest[dumpAt + 1] : null;
if (!file || (mode !== "indexed" && mode !== "stream")) {
  console.error("usage: node mcap_check.mjs indexed|stream FILE [--dump DIR]");
  process.exit(2);
}
try {
  const out = mode === "indexed" ? await indexed(file, dumpDir) : await stream(file);
  process.stdout.write(JSON.stringify(out) + "\n");
} catch (e) {
  process.stdout.write(JSON.stringify({ reader: mode, fatal: String(e && e.message ? e.message : e) }) + "\n");
  process.exit(1);
}
