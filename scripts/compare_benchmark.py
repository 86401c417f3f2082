#!/usr/bin/python3
"""Compares two `glassnav-sim --benchmark` results.json files method by method: a candidate against a
reference (e.g. the committed docs/benchmarks/reference-e440808/results.json).

The candidate passes when, per method, the reached-all, collision and impact counts are the same and the
mean path length, duration and contacts lie within one reference standard deviation of the reference mean
(run-to-run noise). Runs identical apart from timing fields are reported as such. Prints a markdown table
and the wall, CPU and per-stage times of both; exit code 1 when a method differs beyond noise.

Usage: compare_benchmark.py REFERENCE.json CANDIDATE.json
       compare_benchmark.py --strip IN.json OUT.json   (drop the per-run track and log, to commit a reference)
"""
import json
import sys

TIMING_FIELDS = ("timing", "wall_time_s", "peak_rss_mb")


def key(s):
    return s["method"] + ("/" + s["policy"] if s.get("policy") else "")


def strip(src, dst):
    data = json.load(open(src))
    for run in data["runs"]:
        run.pop("track", None)
        run.pop("log", None)
    with open(dst, "w") as f:
        json.dump(data, f, indent=1)
        f.write("\n")


def comparable(run):
    return {k: v for k, v in run.items() if k not in TIMING_FIELDS + ("track", "log")}


def main(argv):
    if len(argv) == 4 and argv[1] == "--strip":
        strip(argv[2], argv[3])
        return 0
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    ref, cand = (json.load(open(p)) for p in argv[1:3])
    ref_sum = {key(s): s for s in ref["summary"]}
    ok = True
    print("| method | reached all | collisions | impacts | path avg (m) | duration avg (s) | contacts avg | verdict |")
    print("|---|---|---|---|---|---|---|---|")
    for s in cand["summary"]:
        r = ref_sum.get(key(s))
        if r is None:
            print(f"| {key(s)} | no reference | | | | | | differs |")
            ok = False
            continue
        same = all(s[k] == r[k] for k in ("reached_all", "collisions", "impacts"))
        close = all(abs(s[k]["avg"] - r[k]["avg"]) <= r[k]["std"] + 1e-9
                    for k in ("path_length_m", "duration_s", "contacts"))
        verdict = "same" if same and close else "differs"
        ok = ok and verdict == "same"
        cells = [f"{s['reached_all']} ({r['reached_all']})", f"{s['collisions']} ({r['collisions']})",
                 f"{s['impacts']} ({r['impacts']})"]
        for k in ("path_length_m", "duration_s", "contacts"):
            cells.append(f"{s[k]['avg']:.1f} ({r[k]['avg']:.1f} ± {r[k]['std']:.1f})")
        print(f"| {key(s)} | " + " | ".join(cells) + f" | {verdict} |")
    identical = sum(comparable(a) == comparable(b) for a, b in zip(ref["runs"], cand["runs"]))
    print(f"\nruns identical to the reference apart from timing fields: {identical}/{len(cand['runs'])}")
    for name, d in (("reference", ref), ("candidate", cand)):
        t = d.get("timing", {})
        stages = ", ".join(f"{k} {v:.1f}" for k, v in t.items()) if t else "not recorded"
        cpu = d.get("cpu_time_s")
        cpu_text = f"{cpu:.1f} s CPU" if cpu is not None else "CPU not recorded"
        print(f"{name}: {d['wall_time_s']:.1f} s wall, {cpu_text}; by stage [s]: {stages}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
