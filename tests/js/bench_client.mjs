// node bench_client.mjs URL RIG SECONDS [DECIMATION]
// For tests/bench/bench_bridge.py: the npm Foxglove client subscribed to
// /rigRIG/pamhil_PlantState (every state unless DECIMATION) and to
// /bridge/stats for SECONDS. RESULT: states received, every stats message.
import { connect, result, sleep, waitChannel } from "./foxglove.mjs";

const [url, rig, seconds, decimation] = process.argv.slice(2);
const s = await connect(url);
let states = 0;
const stats = [];
const ch = await waitChannel(s, `/rig${rig}/pamhil_PlantState`);
const st = await waitChannel(s, "/bridge/stats");
const sub = { id: 1, channelId: ch.id };
if (decimation) sub.decimation = Number(decimation);
s.subs.set(1, () => states++);
s.subs.set(2, (m) => stats.push(m));
s.ws.send(JSON.stringify({ op: "subscribe", subscriptions: [sub, { id: 2, channelId: st.id }] }));
await sleep(Number(seconds) * 1000);
s.client.close();
result({ states, stats });
process.exit(0);
