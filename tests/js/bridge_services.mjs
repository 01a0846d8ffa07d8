// node bridge_services.mjs URL RIG RECORD_NAME PUBLISH(0|1)
// Services and clientPublish through the npm Foxglove client:
// record_start (a file name in pamhild's record_dir) / a second
// record_start refused while the first runs / record_stop, a path refused by
// pamhild with its reason, plant_reset, a ValveCommand published on
// /rigRIG/pamhil_ValveCommand (applied when the bridge allows publishing:
// PlantState.last_valve_seq and valve_mode show it), the watchdog trip
// that follows, safety_reset; malformed service calls. RESULT: each reply
// and what the states showed.
import { call, connect, publish, result, sleep, subscribe, waitFor } from "./foxglove.mjs";

const [url, rig, recName, pub] = process.argv.slice(2);
const s = await connect(url);
const r = { capabilities: s.info.capabilities };
let state = null, status = null;
const events = [];
await subscribe(s, `/rig${rig}/pamhil_PlantState`, (m) => (state = m));
await subscribe(s, `/rig${rig}/pamhil_ServerStatus`, (m) => (status = m));
await subscribe(s, `/rig${rig}/pamhil_SafetyEvent`, (m) => events.push(m));
await waitFor(() => state && status, 20000, "PlantState and ServerStatus");

// the service answers when pamhild's answer reaches the bridge; the ServerStatus
// channel may bring that status a little later: wait for it (10 s), then look
const statusShows = async (want) => {
  try { await waitFor(() => status.recording === want, 10000, `ServerStatus.recording ${want}`); } catch { }
  return status.recording;
};
r.record_start = await call(s, `/rig${rig}/record_start`, { name: recName });
r.status_recording_after_start = await statusShows(true);
r.record_start_again = await call(s, `/rig${rig}/record_start`, { name: `again-${recName}` });
r.record_stop = await call(s, `/rig${rig}/record_stop`);
r.status_recording_after_stop = await statusShows(false);
r.record_path = await call(s, `/rig${rig}/record_start`, { name: "/tmp/pamhil-bridge-escape.csv" });
try { await call(s, `/rig${rig}/record_start`, { path: recName }); r.bad_request = "accepted"; }
catch (e) { r.bad_request = String(e.message); }
try { await call(s, `/rig${rig}/plant_reset`, { unexpected: 1 }); r.bad_field = "accepted"; }
catch (e) { r.bad_field = String(e.message); }

const before = state.seq;
r.plant_reset = await call(s, `/rig${rig}/plant_reset`);
r.t_after_reset = state.t_sim_s;
r.seq_before_reset = before;
r.seq_after_reset = state.seq;

// clientPublish: one FILL command
const statusesBefore = s.statuses.length;
const applied0 = status.commands_applied;
const chId = s.client.advertise({ topic: `/rig${rig}/pamhil_ValveCommand`, encoding: "json", schemaName: "pamhil::ValveCommand" });
await sleep(300);
publish(s, chId, { mode: 2, u: 0 });
const t0 = Date.now();
await waitFor(() => (state.valve_mode === 2 && state.last_valve_seq > 0) || Date.now() - t0 > 4000, 6000, "the command applied or 4 s");
r.valve_applied = state.valve_mode === 2 && state.last_valve_seq > 0;
r.last_valve_seq = state.last_valve_seq;
await sleep(1500); // 10 ServerStatus periods
r.commands_applied_delta = status.commands_applied - applied0;
r.publish_statuses = s.statuses.slice(statusesBefore);
publish(s, 4242, { mode: 1 }); // a channel never advertised
publish(s, chId, { mode: "fill" }); // wrong type
publish(s, chId, { mode: 1, bogus: 2 }); // unknown field
await sleep(500);
r.bad_publish_statuses = s.statuses.slice(statusesBefore + r.publish_statuses.length);

if (r.valve_applied) {
  // nobody streams commands now: the watchdog trips
  await waitFor(() => state.safety_state === 1, 10000, "the watchdog trip");
  await waitFor(() => events.some((e) => e.to_state === 1), 10000, "the SafetyEvent of the trip");
  r.trip_cause = events.filter((e) => e.to_state === 1).pop().cause;
  // no live controller: pamhild refuses the reset, and the reply says so
  r.safety_reset_tripped = await call(s, `/rig${rig}/safety_reset`);
  r.state_after_refused = status.safety_state;
}
r.plant_reset2 = await call(s, `/rig${rig}/plant_reset`);
r.safety_reset = await call(s, `/rig${rig}/safety_reset`);
await sleep(300);
r.final_safety_state = status.safety_state;
r.errors = s.errors;
s.client.close();
result(r);
process.exit(0);
