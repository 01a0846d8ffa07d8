"""plots.py - --plot: the latency histograms, RSS and apply latency as data
files and gnuplot PNGs."""
import bisect
import collections
import os
import shutil
import subprocess

from .common import log


def plot(soak, outdir):
    os.makedirs(outdir, exist_ok=True)
    if shutil.which("gnuplot") is None:
        log("--plot: gnuplot not found, no plots")
        return
    data = os.path.join(outdir, "latency-hist.dat")
    h = soak.end_lat_hist
    ct = soak.cyclic.hist
    keys = sorted(set(h.b) | (set(ct.b) if ct else set()))
    with open(data, "w") as f:
        f.write("# us pamhild_period_end_count cyclictest_count\n")
        for k in keys:
            f.write(f"{k} {h.b.get(k, 0)} {ct.b.get(k, 0) if ct else 0}\n")
    logdata = os.path.join(outdir, "latency-hist-log.dat")
    with open(logdata, "w") as f:  # 16 bins a decade, counts per bin (the whole range, overflows too)
        f.write("# bin_low_us bin_high_us pamhild_count cyclictest_count\n")
        edges = [10 ** (i / 16) for i in range(0, 16 * 6)]
        lo_counts = collections.Counter()
        for src, hist in ((0, h), (1, ct)):
            if hist is None:
                continue
            for us, n in hist.b.items():
                lo_counts[(bisect.bisect_right(edges, max(us, 1)) - 1, src)] += n
            if hist.over and hist.max:
                lo_counts[(bisect.bisect_right(edges, hist.max) - 1, src)] += hist.over
        for i in range(len(edges) - 1):
            a_, b_ = lo_counts[(i, 0)], lo_counts[(i, 1)]
            if a_ or b_:
                f.write(f"{edges[i]:.2f} {edges[i + 1]:.2f} {a_} {b_}\n")
    rss = os.path.join(outdir, "rss.dat")
    with open(rss, "w") as f:
        f.write("# t_s rss_kib server\n")
        for t, r, i in soak.rss_series:
            f.write(f"{t:.1f} {r} {i}\n")
    lat = os.path.join(outdir, "apply-latency-hist.dat")
    with open(lat, "w") as f:
        f.write("# us count (ValveCommand sent -> end of the period that applied it)\n")
        for k in sorted(soak.ledger.lat.b):
            f.write(f"{k} {soak.ledger.lat.b[k]}\n")
    title = f"pamhil-soak {soak.summary['duration_s']:.0f} s, {soak.a.rate:g} Hz, stress {soak.a.stress}"
    gp = f"""set terminal pngcairo size 1000,600 font ',10'
set output '{outdir}/latency-hist.png'
set title '{title}: latency histograms'
set logscale xy
set xlabel 'latency [us] (16 bins a decade)'
set ylabel 'periods / samples per bin'
plot '{logdata}' using (sqrt($1*$2)):($3>0?$3:1/0) with histeps lw 2 title 'pamhild wake + compute (recording)', \\
     '{logdata}' using (sqrt($1*$2)):($4>0?$4:1/0) with histeps lw 2 title 'cyclictest ({soak.cyclic.result["mode"] if soak.cyclic.result else "none"})'
set output '{outdir}/latency-hist-zoom.png'
unset logscale x
set xlabel 'latency [us] (1 us bins)'
set xrange [0:200]
plot '{data}' using 1:($2>0?$2:1/0) with impulses lw 2 title 'pamhild wake + compute (recording)', \\
     '{data}' using ($1+0.4):($3>0?$3:1/0) with impulses lw 2 title 'cyclictest ({soak.cyclic.result["mode"] if soak.cyclic.result else "none"})'
set output '{outdir}/rss.png'
unset logscale y
set xrange [*:*]
set title '{title}: pamhild resident memory'
set xlabel 'time [s]'
set ylabel 'VmRSS [KiB]'
plot '{rss}' using 1:2 with linespoints title 'pamhild RSS'
set output '{outdir}/apply-latency-hist.png'
set logscale y
set title '{title}: ValveCommand sent -> applied'
set xlabel 'latency [us]'
set ylabel 'commands'
set xrange [0:*]
plot '{lat}' using 1:2 with impulses title 'send -> end of the applying period'
"""
    r = subprocess.run(["gnuplot"], input=gp, capture_output=True, text=True)
    if r.returncode != 0:
        log("gnuplot: " + r.stderr.strip())
    else:
        log(f"plots: {outdir}/latency-hist.png latency-hist-zoom.png rss.png apply-latency-hist.png")
