"""restart_check.py - the restart tests' own reading of a kept pamhil-soak
work directory, independent of pamhil-soak's classification: the servers'
recordings (recording-N.csv, every period) against the controllers' send log
(commands.log, one '# start pid P seq_base B' line per incarnation).

For every applied command (a change of last_valve_seq in a recording) it
finds the controller incarnation that sent it (the largest seq_base below
its seq) and checks: it was sent (in the log), it is applied once, and along
the recordings (in time order, over every server incarnation) the applied
seqs of one controller strictly increase and a later controller's commands
never precede an earlier one's.
"""
import csv
import glob
import os
import re


def read_send_log(path):
    bases, sent = [], set()
    with open(path) as f:
        for line in f:
            m = re.match(r"# start pid (\d+) seq_base (\d+)", line)
            if m:
                bases.append(int(m.group(2)))
            elif line.strip() and line[0] != "#":
                sent.add(int(line.split()[0]))
    return sorted(bases), sent


def applied_transitions(workdir):
    """[(server index, t_mono_ns, seq)] in recording order"""
    out = []
    files = sorted(glob.glob(os.path.join(workdir, "recording-*.csv")),
                   key=lambda p: int(re.search(r"recording-(\d+)\.csv", p).group(1)))
    for k, path in enumerate(files):
        prev = 0
        with open(path) as f:
            for row in csv.DictReader(f):
                if None in row.values() or None in row:
                    continue  # a SIGKILLed server's last row, cut in the middle
                try:
                    seq = int(row["last_valve_seq"])
                    t = int(row["t_mono_ns"])
                except (TypeError, ValueError):
                    continue
                if seq != prev and seq != 0:
                    out.append((k, t, seq))
                prev = seq
    return out, len(files)


def check_restarts(workdir):
    """-> dict of findings (counts; the lists hold the first few offenders)"""
    bases, sent = read_send_log(os.path.join(workdir, "commands.log"))
    tr, n_servers = applied_transitions(workdir)

    def incarnation(seq):
        i = -1
        for j, b in enumerate(bases):
            if seq > b:
                i = j
        return i

    per_ctl = {i: 0 for i in range(len(bases))}
    per_srv = {k: 0 for k in range(n_servers)}
    seen, twice, unsent, backwards, older_ctl = set(), [], [], [], []
    last_seq = {}
    last_ctl = -1
    for k, t, seq in tr:
        i = incarnation(seq)
        per_srv[k] += 1
        if i >= 0:
            per_ctl[i] += 1
        if seq in seen:
            twice.append(seq)
        seen.add(seq)
        if seq not in sent:
            unsent.append((i, seq))
        if i in last_seq and seq <= last_seq[i]:
            backwards.append((i, seq, last_seq[i]))
        last_seq[i] = max(seq, last_seq.get(i, 0))
        if i < last_ctl:
            older_ctl.append((i, last_ctl, seq))
        last_ctl = max(last_ctl, i)
    return {"controllers": len(bases), "servers": n_servers, "transitions": len(tr),
            "applied_per_controller": per_ctl, "applied_per_server": per_srv,
            "applied_twice": twice[:10], "n_applied_twice": len(twice),
            "applied_not_in_log": unsent[:10], "n_applied_not_in_log": len(unsent),
            "backwards": backwards[:10], "n_backwards": len(backwards),
            "older_controller_after_newer": older_ctl[:10], "n_older_controller_after_newer": len(older_ctl)}
