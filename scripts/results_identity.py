#!/usr/bin/python3
"""Checks that two glassnav-sim --benchmark results.json files are identical apart from timing fields
(issue 17's behaviour check for refactors): every run, case, summary and ratio, compared field by field
after dropping `timing`, `wall_time_s`, `cpu_time_s`, `peak_rss_mb` and `sim_seconds_per_wall_second`
wherever they occur, and the markdown's time line.

Prints the first differing paths (at most 20) and exits 1 when the files differ, 0 when identical.

Usage: results_identity.py REFERENCE.json CANDIDATE.json
"""
import json
import os
import sys

TIMING_FIELDS = {"timing", "wall_time_s", "cpu_time_s", "peak_rss_mb", "sim_seconds_per_wall_second"}
TIMING_PATHS = {"/markdown/time"}  # the markdown's line of wall and CPU times
PATH_FIELDS = {"/protocol/scenes"}  # input files: the same file from another checkout is the same


def diff(a, b, path, out):
    if len(out) >= 20:
        return
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in TIMING_FIELDS or f"{path}/{k}" in TIMING_PATHS:
                continue
            if k not in a or k not in b:
                out.append(f"{path}/{k}: only in {'candidate' if k in b else 'reference'}")
            else:
                diff(a[k], b[k], f"{path}/{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} vs {len(b)} entries")
        for i, (x, y) in enumerate(zip(a, b)):
            diff(x, y, f"{path}[{i}]", out)
    elif path in PATH_FIELDS and isinstance(a, str) and isinstance(b, str):
        if os.path.basename(a) != os.path.basename(b):
            out.append(f"{path}: {a!r} vs {b!r}")
    elif a != b:
        out.append(f"{path}: {a!r} vs {b!r}")


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    ref, cand = (json.load(open(p)) for p in argv[1:3])
    out = []
    diff(ref, cand, "", out)
    for line in out:
        print(line)
    print("identical apart from timing fields" if not out else f"differs ({len(out)}+ paths)")
    return 0 if not out else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
