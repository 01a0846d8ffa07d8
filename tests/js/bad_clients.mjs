// node bad_clients.mjs URL RIG QUEUE_BYTES
// Bad clients against pamhil-bridge while a good one (the npm Foxglove
// client) keeps reading PlantState and /bridge/stats:
//  - malformed requests on one raw `ws` connection: each gets a status op of
//    level error, and the connection stays;
//  - a WebSocket without the foxglove.websocket.v1 subprotocol: refused;
//  - a client that subscribes to PlantState and never reads: its queue stays
//    at its bound and its drops are counted in /bridge/stats;
//  - 50 clients connecting and leaving (gracefully, abruptly, mid-handshake).
// RESULT: what each saw and the bridge's stats before and after.
import { FoxgloveClient, WebSocket, connect, result, sleep, subscribe, waitFor } from "./foxglove.mjs";

const [url, rig, queueBytes] = process.argv.slice(2);
const r = {};
const good = await connect(url);
let stats = null, goodStates = 0;
await subscribe(good, "/bridge/stats", (m) => (stats = m));
await subscribe(good, `/rig${rig}/pamhil_PlantState`, () => goodStates++);
await waitFor(() => stats && goodStates > 0, 20000, "stats and states on the good client");
const stateChannel = good.channels.get(`/rig${rig}/pamhil_PlantState`).id;
r.stats_before = stats;

// raw connection: the messages a Foxglove client never sends
function raw(protocols = [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) {
  const ws = new WebSocket(url, protocols);
  const c = { ws, texts: [], open: false, closed: false, error: null };
  ws.on("open", () => (c.open = true));
  ws.on("message", (data, isBinary) => { if (!isBinary) c.texts.push(JSON.parse(data.toString())); });
  ws.on("close", () => (c.closed = true));
  ws.on("error", (e) => (c.error = String(e.message || e)));
  ws.on("unexpected-response", (req, res) => { c.error = `HTTP ${res.statusCode}`; c.closed = true; });
  return c;
}
const bad = raw();
await waitFor(() => bad.texts.some((t) => t.op === "advertise"), 20000, "advertise on the raw client");
const cases = [
  ["malformed JSON", "{not json"],
  ["JSON that is not an object", "[1,2,3]"],
  ["no op", '{"subscriptions":[]}'],
  ["unknown op", '{"op":"dance"}'],
  ["op of a missing capability", '{"op":"getParameters","parameterNames":[]}'],
  ["subscribe to a channel that does not exist", '{"op":"subscribe","subscriptions":[{"id":1,"channelId":99999}]}'],
  ["subscribe with a string id", '{"op":"subscribe","subscriptions":[{"id":"one","channelId":1}]}'],
  ["subscribe with a bad decimation", '{"op":"subscribe","subscriptions":[{"id":2,"channelId":1,"decimation":0}]}'],
  ["unsubscribe of nothing", '{"op":"unsubscribe","subscriptionIds":[77]}'],
  ["advertise without clientPublish", '{"op":"advertise","channels":[{"id":1,"topic":"/rig1/pamhil_ValveCommand","encoding":"json","schemaName":"x"}]}'],
  ["binary garbage", Buffer.from([0x7f, 0xde, 0xad, 0xbe, 0xef])],
  ["empty binary", Buffer.alloc(0)],
  ["short message data", Buffer.from([0x01, 0x02])],
  ["service call with a bad encoding length", Buffer.from([0x02, 1, 0, 0, 0, 9, 0, 0, 0, 0xff, 0xff, 0xff, 0x7f])],
  ["service call to no service", Buffer.concat([Buffer.from([0x02, 0xe8, 0x03, 0, 0, 1, 0, 0, 0, 4, 0, 0, 0]), Buffer.from("json{}")])],
  ["invalid UTF-8 text", Buffer.from([0x7b, 0x22, 0xff, 0xfe, 0x22, 0x7d]), { binary: false }],
  ["a 70 kB message", "{\"op\":\"subscribe\",\"pad\":\"" + "x".repeat(70000) + "\"}"],
];
r.cases = [];
for (const [what, data, opts] of cases) {
  const before = bad.texts.filter((t) => t.op === "status" && t.level === 2).length;
  bad.ws.send(data, opts || { binary: typeof data !== "string" });
  try {
    await waitFor(() => bad.texts.filter((t) => t.op === "status" && t.level === 2).length > before, 5000, what);
    const st = bad.texts.filter((t) => t.op === "status" && t.level === 2).pop();
    r.cases.push({ what, status: st.message });
  } catch {
    r.cases.push({ what, status: null });
  }
}
r.bad_still_open = bad.open && !bad.closed;
bad.ws.close();

// no subprotocol
const nosub = raw([]);
await waitFor(() => nosub.closed || nosub.error, 10000, "the subprotocol-less client's end");
r.no_subprotocol = { opened: nosub.open, error: nosub.error, closed: nosub.closed, texts: nosub.texts.length };

// a client that never reads: subscribe, then stop reading its socket
const slow = raw();
await waitFor(() => slow.texts.some((t) => t.op === "serverInfo"), 20000, "serverInfo on the slow client");
const slowId = Number(slow.texts.find((t) => t.op === "serverInfo").metadata.client_id);
slow.ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: stateChannel }] }));
await sleep(200);
slow.ws._socket.pause(); // the kernel buffers fill, then the bridge's queue
const mine = () => (stats.per_client || []).find((c) => c.id === slowId);
await waitFor(() => mine() && mine().dropped > 1000, 120000, "1000 drops counted for the slow client");
r.slow = mine();
const before = goodStates;
await sleep(1000);
r.good_states_while_slow = goodStates - before;
r.rss_with_slow = stats.rss_kB;

// 50 clients coming and going
r.churn = { served: 0, errors: 0 };
for (let i = 0; i < 50; i++) {
  if (i % 5 === 4) { // leaves in the middle of its handshake
    const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
    ws.on("error", () => {});
    await sleep(5);
    ws.terminate();
    continue;
  }
  try {
    const c = await connect(url, 10000);
    let n = 0;
    await subscribe(c, `/rig${rig}/pamhil_PlantState`, () => n++);
    await waitFor(() => n > 0, 10000, "a state");
    r.churn.served++;
    if (i % 2) c.ws.terminate(); else c.client.close();
  } catch (e) {
    r.churn.errors++;
  }
}
slow.ws.terminate();
await waitFor(() => stats.clients === 1, 20000, "only the good client left");
await sleep(1500);
r.stats_after = stats;
const last = goodStates;
await sleep(1000);
r.good_states_after = goodStates - last;
good.client.close();
result(r);
process.exit(0);
