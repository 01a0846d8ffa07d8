"""test_ctl_safety_history.py - `pamctl safety status --json` reports the
server's last SafetyEvent whenever one exists. The event is TRANSIENT_LOCAL
history: a fresh pamctl gets it some time after its reader matched the
server's writer (Cyclone's NACK delay, and seconds on a slow machine), often
after the first ServerStatus, which arrives live at 10 Hz. So pamctl waits
until the newest event received is the one the status says must exist.

TRIPS times: a pressure-sensor bias trips the safety layer (pressure_limit;
no ValveCommand is ever sent, so the watchdog stays unarmed and a reset needs
no live controller), then the bias is cleared and the trip reset. After each
trip and each reset a new pamctl runs `safety status --json` at once (again
while its status still predates the transition); every one of these runs must
exit 0 and be consistent: a trip count > 0 comes with a last_event that leads
to the state reported, and names this trip (or its reset) by its period."""
from ctl_harness import Server, check, fail, parse_args

TRIPS = 10
BIAS_MPA = "0.9"  # above pressure_max (0.75 MPa gauge at rest)
MAX_TRIES = 20    # status runs per transition until the status shows it

args = parse_args()


def status(srv, n_runs):
    sf, line = srv.ctl_json("safety", "status", "--json")
    n_runs[0] += 1
    ev = sf.get("last_event")
    if sf["trips"] > 0:
        if ev is None:
            fail(f"run {n_runs[0]}: {sf['trips']} trips but no last_event: {line}")
        if ev["to"] != sf["state"]:
            fail(f"run {n_runs[0]}: state {sf['state']} but the last event leads to {ev['to']}: {line}")
    elif ev is not None:
        fail(f"run {n_runs[0]}: no trip yet, but a last_event: {line}")
    return sf, ev


def wait_state(srv, state, trips, n_runs, what):
    """Status runs until one shows `state` with `trips` trips."""
    for _ in range(MAX_TRIES):
        sf, ev = status(srv, n_runs)
        if sf["state"] == state and sf["trips"] == trips:
            return sf, ev
    fail(f"{what}: no status with state {state}, {trips} trips in {MAX_TRIES} runs "
         f"(last: {sf['state']}, {sf['trips']} trips)")


with Server(args, args.pamhild, args.pamctl, mode="sim") as srv:
    n_runs = [0]
    sf, ev = status(srv, n_runs)
    check(sf["state"] == "normal" and sf["trips"] == 0 and ev is None,
          "at start: normal, 0 trips, last_event null")
    last_period = -1
    for k in range(1, TRIPS + 1):
        p = srv.ctl("disturb", "sensor-bias", "pressure", BIAS_MPA)
        if p.returncode != 0:
            fail(f"trip {k}: disturb sensor-bias: exit {p.returncode}: {p.stderr.strip()}")
        sf, ev = wait_state(srv, "tripped", k, n_runs, f"trip {k}")
        if not (ev["cause"] == "pressure_limit" and ev["from"] == "normal"
                and ev["period"] > last_period):
            fail(f"trip {k}: last_event is not this trip: {ev}")
        trip_period = ev["period"]
        for words in (["disturb", "clear"], ["safety", "reset"]):
            p = srv.ctl(*words)
            if p.returncode != 0:
                fail(f"trip {k}: pamctl {' '.join(words)}: exit {p.returncode}: {p.stderr.strip()}")
        sf, ev = wait_state(srv, "normal", k, n_runs, f"reset {k}")
        if not (ev["from"] == "tripped" and ev["cause"] == "pressure_limit"
                and ev["period"] >= trip_period):
            fail(f"reset {k}: last_event is not the reset of trip {k}: {ev}")
        last_period = ev["period"]
        print(f"ok: trip {k} (period {trip_period}) and its reset (period {last_period}) "
              f"reported; {n_runs[0]} status runs so far", flush=True)
    check(n_runs[0] >= 2 * TRIPS + 1,
          f"{n_runs[0]} pamctl safety status runs, each with the last SafetyEvent")
