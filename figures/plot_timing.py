#!/usr/bin/python3
"""Fig. 7: per-agent AutoRVO update time (a) against neighbours at 100 samples and (b) against
samples at 5 neighbours, as two matplotlib line plots.

usage: plot_timing.py TIMING.csv OUT.png [--title TEXT]

TIMING.csv is the benchmark's CSV (`autorvo bench`, issue 7). Columns are found by name:
neighbours (neighbours|neighbors|n), samples (samples|m), the time per update in microseconds
(cpu_median_us|median_us|us_per_update|time_us|mean_us|us) and optionally the series
(series|sweep: N or neighbours = the neighbour sweep, M or samples = the sample sweep).
Without a sweep column, rows with samples == 100 make (a) and rows with neighbours == 5 make (b).
Also writes OUT.png's data as OUT-plotted.csv (the points drawn)."""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def pick(header, names):
    low = [h.strip().lower() for h in header]
    for n in names:
        if n in low:
            return header[low.index(n)]
    return None


def main(argv):
    if len(argv) < 3:
        sys.stderr.write(__doc__)
        return 2
    src, out = argv[1], argv[2]
    title = argv[argv.index("--title") + 1] if "--title" in argv else ""
    try:
        with open(src, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.stderr.write(f"plot_timing.py: {src}: {e.strerror}\n")
        return 3
    if not rows:
        sys.stderr.write(f"plot_timing.py: {src}: no rows\n")
        return 3
    header = list(rows[0].keys())
    cn = pick(header, ["neighbours", "neighbors", "n"])
    cm = pick(header, ["samples", "m"])
    ct = pick(header, ["cpu_median_us", "median_us", "us_per_update", "time_us", "mean_us", "us"])
    cs = pick(header, ["series", "sweep"])
    missing = [w for w, c in (("neighbours", cn), ("samples", cm), ("time (us)", ct)) if c is None]
    if missing:
        sys.stderr.write(f"plot_timing.py: {src}: no column for {', '.join(missing)} "
                         f"(header: {', '.join(header)})\n")
        return 3

    def num(r, c, line):
        try:
            return float(r[c])
        except (TypeError, ValueError):
            sys.stderr.write(f"plot_timing.py: {src}:{line}: column {c}: not a number: {r[c]!r}\n")
            raise SystemExit(3)

    a, b = {}, {}
    for i, r in enumerate(rows, start=2):
        n, m, t = num(r, cn, i), num(r, cm, i), num(r, ct, i)
        sweep = (r.get(cs) or "").strip().lower() if cs else ""
        if sweep in ("n",) or sweep.startswith("neigh") or (not sweep and m == 100):
            a.setdefault(n, []).append(t)
        if sweep in ("m",) or sweep.startswith("sampl") or (not sweep and n == 5):
            b.setdefault(m, []).append(t)
    if not a or not b:
        sys.stderr.write(f"plot_timing.py: {src}: need rows at 100 samples and at 5 neighbours\n")
        return 3

    def median(v):
        v = sorted(v)
        k = len(v) // 2
        return v[k] if len(v) % 2 else 0.5 * (v[k - 1] + v[k])

    fig, axes = plt.subplots(2, 1, figsize=(6.4, 6.4), dpi=120)
    plotted = [("panel", "neighbours", "samples", "us_per_update")]
    for ax, data, xlabel, fixed, label in (
            (axes[0], a, "neighbours N", "100 samples", "(a)"),
            (axes[1], b, "sampled candidates M", "5 neighbours", "(b)")):
        xs = sorted(data)
        ys = [median(data[x]) for x in xs]
        ax.plot(xs, ys, marker="o", color="#1f4e9a", linewidth=1.8)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(("CPU " if ct.lower().startswith("cpu") else "") + "time per update (µs)")
        ax.set_title(f"{label} {fixed}", loc="left", fontsize=10)
        ax.set_ylim(bottom=0)
        ax.grid(True, alpha=0.3)
        for x, y in zip(xs, ys):
            plotted.append((label, x if label == "(a)" else 5, 100 if label == "(a)" else x, y))
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(out)
    with open(out.rsplit(".", 1)[0] + "-plotted.csv", "w", newline="") as f:
        csv.writer(f).writerows(plotted)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
