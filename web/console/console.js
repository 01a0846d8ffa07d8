// pamhil web console: a Foxglove WebSocket client (foxglove.websocket.v1)
// of pamhil-bridge, in plain JS. Subscribes to one rig's PlantState
// (decimated to about PLOT_HZ), ServerStatus and SafetyEvent; calls the
// bridge's services (safety reset, plant reset, record start / stop); when
// the bridge allows publishing, injects faults as Disturbance samples.
// URL query: ?rig=N (default: the first rig advertised), ?ws=URL.
"use strict";

const PLOT_HZ = 200;       // PlantState samples per second the plots take
const WINDOW_S = 10;       // sliding window of plant time
const REDRAW_MS = 100;
// The names of enumerated values (causes, modes, safety states, faults,
// reject reasons) come from the JSON Schemas the bridge advertises (the
// contract's, idl/pamhil_json.c): a field's oneOf of {const, title,
// description: the wire name}, an indexed array's prefixItems. Values stay
// integers on the wire.
const names = { cause: new Map(), mode: new Map(), safety: new Map(), fault: new Map(), reject: [] };

const params = new URLSearchParams(location.search);
const wsUrl = params.get("ws") || `ws://${location.host}/`;
const wantRig = params.has("rig") ? Number(params.get("rig")) : null;
const $ = (id) => document.getElementById(id);
const decoder = new TextDecoder();
const encoder = new TextEncoder();

const st = {
  ws: null, caps: [], rig: null, channels: new Map(), services: new Map(), subs: new Map(),
  nextSub: 1, nextCall: 1, calls: new Map(), disturbanceChannel: null, statePending: false,
  t: [], xm: [], vm: [], p: [], valve: [], trips: new Set(), status: null,
};

function enumNames(schema, field) {
  const p = schema?.properties?.[field] ?? {};
  return (p.oneOf ?? p.prefixItems ?? []).map((e, i) => [e.const ?? i, e.description ?? e.title]);
}

function learnNames(channel) {
  let schema;
  try { schema = JSON.parse(channel.schema); } catch { return; }
  const take = (map, field) => { for (const [v, n] of enumNames(schema, field)) map.set(v, n); };
  switch (channel.schemaName) {
    case "pamhil::SafetyEvent": take(names.cause, "cause"); take(names.safety, "to_state"); break;
    case "pamhil::ServerStatus":
      take(names.mode, "mode"); take(names.cause, "safety_cause"); take(names.safety, "safety_state");
      names.reject = enumNames(schema, "rejected").map(([, n]) => n);
      break;
    case "pamhil::Disturbance": take(names.fault, "kind"); break;
  }
}

const nameOf = (map, v) => map.get(v) ?? String(v);

function log(text, error) {
  const li = document.createElement("li");
  li.textContent = `${new Date().toLocaleTimeString()} ${text}`;
  if (error) li.className = "error";
  $("log").prepend(li);
  while ($("log").children.length > 50) $("log").lastChild.remove();
}

function makePlot(el, label, stroke, stepped) {
  const opts = {
    width: el.clientWidth - 12, height: 150, legend: { show: false },
    scales: { x: { time: false } },
    axes: [{ label: "plant time [s]", size: 30 }, { size: 60 }],
    series: [{}, { label, stroke, width: 1.5, paths: stepped ? uPlot.paths.stepped({ align: 1 }) : undefined }],
  };
  return new uPlot(opts, [[], []], el);
}

const plots = {
  xm: makePlot($("plot-xm"), "X_M", "#1565c0"),
  vm: makePlot($("plot-vm"), "X_M'", "#6a1b9a"),
  p: makePlot($("plot-p"), "p", "#ef6c00"),
  valve: makePlot($("plot-valve"), "valve", "#2e7d32", true),
};

function send(obj) { st.ws.send(JSON.stringify(obj)); }

function subscribe(topic, onMessage, decimation) {
  const ch = [...st.channels.values()].find((c) => c.topic === `/rig${st.rig}/${topic}`);
  if (!ch) return false;
  const id = st.nextSub++;
  st.subs.set(id, onMessage);
  const sub = { id, channelId: ch.id };
  if (decimation) sub.decimation = decimation; // pamhil-bridge's extension field
  send({ op: "subscribe", subscriptions: [sub] });
  return true;
}

function callService(name, request, what) {
  const svc = st.services.get(`/rig${st.rig}/${name}`);
  if (!svc) { log(`${what}: the bridge has no service ${name}`, true); return; }
  const callId = st.nextCall++;
  const enc = encoder.encode("json");
  const body = encoder.encode(JSON.stringify(request || {}));
  const buf = new Uint8Array(13 + enc.length + body.length);
  const v = new DataView(buf.buffer);
  v.setUint8(0, 2);
  v.setUint32(1, svc.id, true);
  v.setUint32(5, callId, true);
  v.setUint32(9, enc.length, true);
  buf.set(enc, 13);
  buf.set(body, 13 + enc.length);
  st.calls.set(callId, what);
  st.ws.send(buf);
  log(`${what}: sent`);
}

function injectFault(btn) {
  if (st.disturbanceChannel === null) {
    st.disturbanceChannel = 1;
    send({ op: "advertise", channels: [{ id: 1, topic: `/rig${st.rig}/pamhil_Disturbance`,
      encoding: "json", schemaName: "pamhil::Disturbance" }] });
  }
  const kind = [...names.fault].find(([, n]) => n === btn.dataset.fault);
  if (!kind) { log(`fault: the bridge's schema has no fault ${btn.dataset.fault}`, true); return; }
  const sample = { kind: kind[0], value: Number(btn.dataset.value),
    channel: Number(btn.dataset.channel || 0), at_time_s: -1 };
  const body = encoder.encode(JSON.stringify(sample));
  const buf = new Uint8Array(5 + body.length);
  new DataView(buf.buffer).setUint8(0, 1);
  new DataView(buf.buffer).setUint32(1, st.disturbanceChannel, true);
  buf.set(body, 5);
  st.ws.send(buf);
  log(`fault: ${btn.textContent}`);
}

function onState(s) {
  const n = st.t.length;
  if (n > 0 && s.t_sim_s < st.t[n - 1]) for (const k of ["t", "xm", "vm", "p", "valve"]) st[k] = []; // plant reset
  st.t.push(s.t_sim_s); st.xm.push(s.arm_position_m); st.vm.push(s.arm_velocity_m_s);
  st.p.push(s.pressure_MPa_gauge); st.valve.push(s.valve_mode);
  let drop = 0;
  while (drop < st.t.length && st.t[drop] < s.t_sim_s - WINDOW_S) drop++;
  if (drop > 0) for (const k of ["t", "xm", "vm", "p", "valve"]) st[k].splice(0, drop);
  st.lastState = s;
}

function showSafety(state, cause) {
  const tripped = state === 1;
  $("safety-state").textContent = tripped ? "TRIPPED" : "NORMAL";
  $("safety-state").className = "badge " + (tripped ? "tripped" : "normal");
  $("safety-cause").textContent = tripped ? `cause: ${nameOf(names.cause, cause)}` : "";
}

function onStatus(s) {
  st.status = s;
  $("mode").textContent = `${nameOf(names.mode, s.mode)} ${s.rate_hz} Hz`;
  $("trips").textContent = s.safety_trips;
  for (const [k, t] of [["wake", s.wake_latency], ["comp", s.compute]])
    for (const q of ["p50", "p99", "max"]) $(`${k}-${q}`).textContent = t[`${q}_us`] === null ? "-" : t[`${q}_us`].toFixed(1);
  $("periods").textContent = s.periods;
  $("overruns").textContent = s.overruns;
  const rejected = s.rejected.map((n, i) => [names.reject[i] ?? String(i), n]).filter(([, n]) => n > 0);
  $("rejected").textContent = rejected.length ? rejected.map(([k, n]) => `${k} ${n}`).join(", ") : "none";
  $("rt").textContent = s.rt_scheduling ? "yes" : "no";
  $("recording").textContent = s.recording ? "on" : "off";
  if (!st.lastState) showSafety(s.safety_state, s.safety_cause);
  if (!st.statePending) {
    st.statePending = true;
    subscribe("pamhil_PlantState", (m) => onState(m), Math.max(1, Math.round(s.rate_hz / PLOT_HZ)));
  }
}

function onEvent(e) {
  if (e.to_state !== 1 || st.trips.has(e.seq)) return;
  st.trips.add(e.seq);
  const li = document.createElement("li");
  li.textContent = `t ${e.t_sim_s.toFixed(3)} s: ${nameOf(names.cause, e.cause)} (${Number(e.detail).toPrecision(4)} vs bound ${Number(e.bound).toPrecision(4)})`;
  li.dataset.cause = nameOf(names.cause, e.cause);
  $("trip-list").prepend(li);
}

function pickRig() {
  if (st.rig !== null) return;
  const rigs = [...st.channels.values()].map((c) => /^\/rig(\d+)\//.exec(c.topic)).filter(Boolean).map((m) => Number(m[1]));
  if (rigs.length === 0) return;
  st.rig = wantRig !== null && rigs.includes(wantRig) ? wantRig : (wantRig === null ? rigs[0] : null);
  if (st.rig === null) return;
  $("rig").textContent = `rig ${st.rig}`;
  subscribe("pamhil_ServerStatus", onStatus);
  subscribe("pamhil_SafetyEvent", onEvent);
}

function onText(msg) {
  switch (msg.op) {
    case "serverInfo":
      st.caps = msg.capabilities || [];
      $("faults").hidden = !st.caps.includes("clientPublish");
      break;
    case "advertise":
      for (const c of msg.channels) { st.channels.set(c.id, c); learnNames(c); }
      pickRig();
      break;
    case "unadvertise":
      for (const id of msg.channelIds) st.channels.delete(id);
      break;
    case "advertiseServices":
      for (const s of msg.services) st.services.set(s.name, s);
      for (const b of ["btn-reset", "btn-plant-reset", "btn-rec-start", "btn-rec-stop"]) $(b).disabled = false;
      break;
    case "status":
      log(`bridge: ${msg.message}`, msg.level >= 2);
      break;
    case "serviceCallFailure":
      log(`${st.calls.get(msg.callId) || "call"}: failed: ${msg.message}`, true);
      st.calls.delete(msg.callId);
      break;
  }
}

function onBinary(buf) {
  const v = new DataView(buf);
  const op = v.getUint8(0);
  if (op === 1) {
    const handler = st.subs.get(v.getUint32(1, true));
    if (handler) handler(JSON.parse(decoder.decode(new Uint8Array(buf, 13))));
  } else if (op === 2) {
    $("plant-time").textContent = `t ${(Number(v.getBigUint64(1, true)) / 1e9).toFixed(2)} s`;
  } else if (op === 3) {
    const callId = v.getUint32(5, true);
    const encLen = v.getUint32(9, true);
    const reply = JSON.parse(decoder.decode(new Uint8Array(buf, 13 + encLen)));
    log(`${st.calls.get(callId) || "call"}: ${reply.message}`, !reply.ok);
    st.calls.delete(callId);
  }
}

function connect() {
  st.ws = new WebSocket(wsUrl, ["foxglove.websocket.v1"]);
  st.ws.binaryType = "arraybuffer";
  st.ws.onopen = () => { $("conn").textContent = "connected"; $("conn").className = "badge on"; };
  st.ws.onclose = () => {
    $("conn").textContent = "disconnected"; $("conn").className = "badge off";
    Object.assign(st, { channels: new Map(), services: new Map(), subs: new Map(), rig: null,
      statePending: false, disturbanceChannel: null, lastState: null });
    setTimeout(connect, 2000);
  };
  st.ws.onmessage = (ev) => (typeof ev.data === "string" ? onText(JSON.parse(ev.data)) : onBinary(ev.data));
}

function redraw() {
  const s = st.lastState;
  if (!s) return;
  plots.xm.setData([st.t, st.xm]);
  plots.vm.setData([st.t, st.vm]);
  plots.p.setData([st.t, st.p]);
  plots.valve.setData([st.t, st.valve]);
  $("last-xm").textContent = s.arm_position_m.toFixed(4);
  $("last-vm").textContent = s.arm_velocity_m_s.toFixed(4);
  $("last-p").textContent = s.pressure_MPa_gauge.toFixed(4);
  $("last-valve").textContent = String(s.valve_mode);
  showSafety(s.safety_state, s.safety_cause);
}

$("btn-reset").onclick = () => callService("safety_reset", {}, "safety reset");
$("btn-plant-reset").onclick = () => callService("plant_reset", {}, "plant reset");
$("btn-rec-start").onclick = () => callService("record_start", { name: $("rec-name").value }, "record start");
$("btn-rec-stop").onclick = () => callService("record_stop", {}, "record stop");
for (const b of document.querySelectorAll("#faults button")) b.onclick = () => injectFault(b);
window.addEventListener("resize", () => {
  for (const p of Object.values(plots)) p.setSize({ width: p.root.parentElement.clientWidth - 12, height: 150 });
});

// for tests and the curious: the last value each plot was given
window.pamConsole = {
  state: st,
  names,
  plotLast: (name) => { const d = plots[name].data[1]; return d.length ? d[d.length - 1] : null; },
};

setInterval(redraw, REDRAW_MS);
connect();
