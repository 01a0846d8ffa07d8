// Helpers over the npm @foxglove/ws-protocol client (with `ws` for Node),
// shared by the bridge tests. Nothing here speaks the protocol itself: the
// FoxgloveClient does.
import pkg from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = pkg;
export { FoxgloveClient, WebSocket };

const decoder = new TextDecoder();
const encoder = new TextEncoder();

export function sleep(ms) {
  return new Promise((r) => setTimeout(r, ms));
}

export async function waitFor(cond, timeoutMs, what) {
  const t0 = Date.now();
  while (!cond()) {
    if (Date.now() - t0 > timeoutMs) throw new Error(`timed out (${timeoutMs} ms) waiting for ${what}`);
    await sleep(20);
  }
}

// A connected FoxgloveClient with what the server announced so far:
// info, channels by topic, services by name, statuses, and per-topic
// decoded messages (handlers[topic](msg, timestamp) when subscribed).
export async function connect(url, timeoutMs = 20000) {
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const s = { ws, client, info: null, channels: new Map(), services: new Map(), statuses: [],
    subs: new Map(), replies: new Map(), failures: new Map(), times: 0, closed: false, errors: [] };
  client.on("serverInfo", (i) => (s.info = i));
  client.on("advertise", (cs) => cs.forEach((c) => s.channels.set(c.topic, c)));
  client.on("advertiseServices", (ss) => ss.forEach((x) => s.services.set(x.name, x)));
  client.on("status", (st) => s.statuses.push(st));
  client.on("time", () => s.times++);
  client.on("error", (e) => s.errors.push(String(e)));
  client.on("close", () => (s.closed = true));
  client.on("message", (m) => {
    const sub = s.subs.get(m.subscriptionId);
    if (sub) {
      const text = decoder.decode(m.data);
      sub(JSON.parse(text), m.timestamp, text);
    }
  });
  client.on("serviceCallResponse", (r) => s.replies.set(r.callId, JSON.parse(decoder.decode(r.data))));
  client.on("serviceCallFailure", (f) => s.failures.set(f.callId, f.message));
  await waitFor(() => s.info !== null && s.channels.size > 0, timeoutMs, `serverInfo and advertise from ${url}`);
  return s;
}

export async function waitChannel(s, topic, timeoutMs = 20000) {
  await waitFor(() => s.channels.has(topic), timeoutMs, `channel ${topic}`);
  return s.channels.get(topic);
}

export async function subscribe(s, topic, handler) {
  const ch = await waitChannel(s, topic);
  const id = s.client.subscribe(ch.id);
  s.subs.set(id, handler);
  return id;
}

let nextCall = 1;
// Call a service; the reply JSON, or throws with the failure message.
export async function call(s, name, request = {}, timeoutMs = 20000) {
  await waitFor(() => s.services.has(name), timeoutMs, `service ${name}`);
  const callId = nextCall++;
  s.client.sendServiceCallRequest({ serviceId: s.services.get(name).id, callId, encoding: "json",
    data: encoder.encode(JSON.stringify(request)) });
  await waitFor(() => s.replies.has(callId) || s.failures.has(callId), timeoutMs, `reply to ${name}`);
  if (s.failures.has(callId)) throw new Error(`${name} failed: ${s.failures.get(callId)}`);
  return s.replies.get(callId);
}

export function publish(s, channelId, obj) {
  s.client.sendMessage(channelId, encoder.encode(JSON.stringify(obj)));
}

// Print one result line the Python side reads: RESULT {json}
export function result(obj) {
  console.log("RESULT " + JSON.stringify(obj));
}
