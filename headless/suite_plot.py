# One figure per family from an `autorvo suite report` report.json (embedded in the autorvo
# binary; run as python3 -c SCRIPT REPORT_JSON OUT_DIR). Exit 4 when matplotlib is missing.
import json
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.stderr.write("matplotlib is not installed for %s\n" % sys.executable)
    sys.exit(4)


def spread_points(values, centre, width=0.28):
    # Deterministic horizontal offsets (no random jitter: the figure is a pure function of the data).
    n = len(values)
    if n <= 1:
        return [centre] * n
    return [centre - width / 2 + width * i / (n - 1) for i in range(n)]


def box_panel(ax, labels, rows, key, ref, ylabel, title):
    data = []
    for label in labels:
        data.append([r[key] for r in rows if r["label"] == label and r["status"] == "ok" and r[key] is not None])
    positions = list(range(1, len(labels) + 1))
    nonempty = [(p, d) for p, d in zip(positions, data) if d]
    if nonempty:
        ax.boxplot([d for _, d in nonempty], positions=[p for p, _ in nonempty], widths=0.5,
                   showfliers=False, medianprops={"color": "black"})
    for p, d in zip(positions, data):
        ax.scatter(spread_points(sorted(d), p), sorted(d), s=9, alpha=0.6, zorder=3)
    ax.axhline(ref, color="grey", linestyle="--", linewidth=0.8)
    if key == "at_goal_pct":
        ax.set_ylim(-3, 103)
    ax.set_xticks(positions)
    ax.set_xticklabels(labels, rotation=20, ha="right")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)


def main():
    report_path, out_dir = sys.argv[1], sys.argv[2]
    with open(report_path) as f:
        report = json.load(f)
    labels = report["labels"]
    seeds = report["seeds"] or "scene seeds"
    build = ", ".join(report["builds"]) or report["suite"]["planned_by"]
    for family in report["families"]:
        rows = [r for r in report["per_row"] if r["family"] == family]
        groups = {g["label"]: g for g in report["groups"] if g["group"] == family}
        fig, axes = plt.subplots(1, 3, figsize=(13.5, 4.2))
        box_panel(axes[0], labels, rows, "at_goal_pct", 95.0, "agents at goal per scene (%)",
                  "Agents at goal (dashed: 95 %)")
        box_panel(axes[1], labels, rows, "time_efficiency", 1.0, "travel time / free-flow time",
                  "Time efficiency per scene (dashed: 1)")
        kinds = [("collision_pairs", "colliding pairs"), ("obstacle_collisions", "obstacle hits"),
                 ("stalled", "stalled agents"), ("below_95", "scenes < 95 % at goal")]
        width = 0.8 / len(kinds)
        ax = axes[2]
        top = 0
        for j, (key, name) in enumerate(kinds):
            xs, ys = [], []
            for i, label in enumerate(labels):
                g = groups.get(label)
                if g is None:
                    continue
                value = g["scenes"] - g["scenes_95"] if key == "below_95" else g[key]
                xs.append(i + 1 - 0.4 + width * (j + 0.5))
                ys.append(value)
                top = max(top, value)
            ax.bar(xs, ys, width=width, label=name)
            for x, y in zip(xs, ys):
                ax.text(x, y, str(y), ha="center", va="bottom", fontsize=7)
        ax.set_xticks(list(range(1, len(labels) + 1)))
        ax.set_xticklabels(labels, rotation=20, ha="right")
        ax.set_title("Safety and liveness (counts over the family)", fontsize=10)
        ax.set_yscale("symlog", linthresh=1)  # counts from 0 to hundreds on one axis
        ax.set_ylabel("count (linear to 1, then log)")
        ax.set_ylim(0, max(1, top) * 6)
        ax.legend(fontsize=7, loc="upper left", ncol=2)
        n = max((g["scenes"] for g in groups.values()), default=0)
        fig.suptitle("%s: %d scenes per method, seeds %s (%s), autorvo %s"
                     % (family, n, seeds, report["seed_policy"], build), fontsize=11)
        fig.tight_layout()
        path = os.path.join(out_dir, "plot-%s.png" % family)
        tmp = path + ".tmp.png"
        fig.savefig(tmp, dpi=110)
        plt.close(fig)
        os.replace(tmp, path)


main()
