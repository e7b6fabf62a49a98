#!/usr/bin/env python3
"""Checks for the suite's CTest runs (tests/headless/suite_smoke.sh), independent of the C++ code.

  suite_check.py report DIR          recompute the report's aggregates from DIR/rows/*/ and compare
  suite_check.py same-metrics A B    two metrics.json equal but for wall-clock timing
  suite_check.py same-rows A B       two rows.csv (or report.csv) equal but for timing columns
"""
import csv
import json
import math
import os
import sys

TIMING = {"cpu_s", "wall_s", "decisions_per_cpu_s", "mean_update_us"}


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def median(values):
    v = sorted(values)
    if not v:
        return None
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def close(a, b, what):
    if a is None or b is None:
        if a is not b and not (a is None and b is None):
            fail("%s: %r vs %r" % (what, a, b))
        return
    if not math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-9):
        fail("%s: report says %r, the rows give %r" % (what, b, a))


def check_report(d):
    plan = list(csv.DictReader(open(os.path.join(d, "plan.csv"))))
    rep = json.load(open(os.path.join(d, "report", "report.json")))
    groups = {}
    for p in plan:
        rd = os.path.join(d, "rows", p["row"])
        m = json.load(open(os.path.join(rd, "metrics.json")))
        r = json.load(open(os.path.join(rd, "row.json")))
        if r["exit_code"] != 0:
            fail("row %s failed" % p["row"])
        travel = sum(a["arrival_s"] for a in r["per_agent"] if a["arrival_s"] is not None and a["free_flow_s"] > 0)
        free = sum(a["free_flow_s"] for a in r["per_agent"] if a["arrival_s"] is not None and a["free_flow_s"] > 0)
        for key in [(p["family"], p["label"]), ("all", p["label"])]:
            g = groups.setdefault(key, {"agents": 0, "at_goal": 0, "collision_pairs": 0, "obstacle_collisions": 0,
                                        "kinematic_violations": 0, "stalled": 0, "gridlocked": 0, "scenes": 0,
                                        "scenes_95": 0, "eff": [], "decisions": 0, "cpu": 0.0})
            g["scenes"] += 1
            for k in ("agents", "collision_pairs", "obstacle_collisions", "kinematic_violations", "stalled",
                      "gridlocked", "decisions"):
                g[k] += m[k]
            g["at_goal"] += m["reached_goal_ever"]
            g["scenes_95"] += 1 if m["reached_goal_ever"] >= 0.95 * m["agents"] else 0
            if free > 0:
                g["eff"].append(travel / free)
            g["cpu"] += r["cpu_s"]
    reported = {(g["group"], g["label"]): g for g in rep["groups"]}
    table = {(row["group"], row["label"]): row for row in csv.DictReader(open(os.path.join(d, "report", "report.csv")))}
    for key, g in groups.items():
        if key not in reported or key not in table:
            fail("no report line for %s" % (key,))
        r, t = reported[key], table[key]
        for k in ("agents", "at_goal", "collision_pairs", "obstacle_collisions", "kinematic_violations", "stalled",
                  "gridlocked", "scenes", "scenes_95", "decisions"):
            if r[k] != g[k] or int(t[k]) != g[k]:
                fail("%s %s: report.json %r, report.csv %r, rows %r" % (key, k, r[k], t[k], g[k]))
        close(100.0 * g["at_goal"] / g["agents"], r["at_goal_pct"], "%s at_goal_pct" % (key,))
        close(100.0 * g["at_goal"] / g["agents"], t["at_goal_pct"], "%s at_goal_pct (csv)" % (key,))
        close(median(g["eff"]), r["scene_time_efficiency"]["median"], "%s time efficiency median" % (key,))
        close(g["decisions"] / g["cpu"], r["decisions_per_cpu_s"], "%s decisions per CPU s" % (key,))
    md = open(os.path.join(d, "report", "report.md")).read()
    policy = rep["seed_policy"]
    if "**%s**" % policy not in md:
        fail("report.md does not state the seed policy (%s)" % policy)
    print("report matches the rows: %d groups, %d rows" % (len(groups), len(plan)))


def same_metrics(a, b):
    ma, mb = json.load(open(a)), json.load(open(b))
    for m in (ma, mb):
        for k in list(m):
            if k in TIMING:
                del m[k]
    diff = sorted(k for k in set(ma) | set(mb) if ma.get(k) != mb.get(k))
    if diff:
        fail("%s and %s differ in %s" % (a, b, diff))
    print("identical metrics (%d keys but timing)" % len(ma))


def same_rows(a, b):
    ra, rb = list(csv.DictReader(open(a))), list(csv.DictReader(open(b)))
    if len(ra) != len(rb):
        fail("%s has %d lines, %s %d" % (a, len(ra), b, len(rb)))
    for x, y in zip(ra, rb):
        for k in x:
            if k not in TIMING and x[k] != y.get(k):
                fail("%s vs %s: %s differs (%r vs %r) in %r" % (a, b, k, x[k], y.get(k), x))
    print("same results in %s and %s (%d lines, timing columns aside)" % (a, b, len(ra)))


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "report":
        check_report(sys.argv[2])
    elif len(sys.argv) == 4 and sys.argv[1] == "same-metrics":
        same_metrics(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 4 and sys.argv[1] == "same-rows":
        same_rows(sys.argv[2], sys.argv[3])
    else:
        print(__doc__)
        sys.exit(2)
