# Bar charts of `autorvo evaluate --diagnose` (embedded in the autorvo binary; run as
# python3 -c SCRIPT DIAGNOSIS_CSV OUT_DIR): one PNG per group (type, speed, interaction,
# horizon), the pooled mean open-loop error of each method per label. Exit 4 without matplotlib.
import csv
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.stderr.write("matplotlib is not installed for %s\n" % sys.executable)
    sys.exit(4)

rows = list(csv.DictReader(open(sys.argv[1])))
out = sys.argv[2]
groups, methods = [], []
pooled = {}  # (group, label, method) -> [sum, samples]
labels = {}
for r in rows:
    g, l, m = r["group"], r["label"], r["method"]
    if g not in groups:
        groups.append(g)
    if m not in methods:
        methods.append(m)
    labels.setdefault(g, [])
    if l not in labels[g]:
        labels[g].append(l)
    n = int(r["samples"])
    acc = pooled.setdefault((g, l, m), [0.0, 0])
    acc[0] += float(r["mean_error_m"]) * n
    acc[1] += n
# Reading order of engine/eval/open_loop_diagnosis.cpp: bins ascending, free before interaction.
ORDER = {"speed": ["<0.5", "0.5-1.5", "1.5-3", ">=3"], "horizon": ["<0.5", "0.5-1", "1-2", ">=2"],
         "interaction": ["free", "interaction"]}
for g in groups:
    ls = sorted(labels[g], key=lambda l: ORDER[g].index(l) if l in ORDER.get(g, []) else len(ORDER.get(g, [])))
    fig, ax = plt.subplots(figsize=(1.6 + 1.1 * len(ls) * max(1, len(methods)) / 3, 3.2), dpi=120)
    width = 0.8 / max(1, len(methods))
    for i, m in enumerate(methods):
        ys = [pooled[(g, l, m)][0] / pooled[(g, l, m)][1] if (g, l, m) in pooled and pooled[(g, l, m)][1] else 0 for l in ls]
        ax.bar([x + (i - (len(methods) - 1) / 2) * width for x in range(len(ls))], ys, width, label=m)
    ax.set_xticks(range(len(ls)))
    ax.set_xticklabels(ls)
    ax.set_ylabel("mean open-loop error (m)")
    ax.set_title("open-loop error by " + g)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "diagnosis-%s.png" % g))
    plt.close(fig)
