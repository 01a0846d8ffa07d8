// node bridge_compare.mjs URL RIG SECONDS OUT.jsonl
// Subscribes to /rigRIG/pamhil_PlantState with the npm Foxglove client for
// SECONDS and writes every message's payload as received, one JSON object a
// line, to OUT (the test compares them with what a DDS reader saw: from the
// text, as JavaScript's numbers cannot hold a uint64 above 2^53). RESULT:
// count, time ops seen, timestamps equal to the decoded plant time.
import fs from "node:fs";
import { connect, result, sleep, subscribe } from "./foxglove.mjs";

const [url, rig, seconds, out] = process.argv.slice(2);
const s = await connect(url);
const lines = [];
let stampOk = 0;
await subscribe(s, `/rig${rig}/pamhil_PlantState`, (m, ts, text) => {
  lines.push(text);
  if (ts === BigInt(Math.round(m.t_sim_s * 1e9))) stampOk++;
});
console.log("READY");
await sleep(Number(seconds) * 1000);
s.client.close();
fs.writeFileSync(out, lines.join("\n") + "\n");
result({ count: lines.length, stamp_ok: stampOk, time_ops: s.times, capabilities: s.info.capabilities,
  channels: [...s.channels.keys()], statuses: s.statuses, errors: s.errors,
  schema: JSON.parse(s.channels.get(`/rig${rig}/pamhil_PlantState`).schema) });
process.exit(0);
