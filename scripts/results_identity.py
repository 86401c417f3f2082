#!/usr/bin/python3
"""Checks that two glassnav-sim --benchmark results.json files are identical apart from timing fields
(issue 17's behaviour check for refactors): every run, case, summary and ratio, compared field by field
after dropping `timing`, `wall_time_s`, `cpu_time_s` and `peak_rss_mb` wherever they occur.

Prints the first differing paths (at most 20) and exits 1 when the files differ, 0 when identical.

Usage: results_identity.py REFERENCE.json CANDIDATE.json
"""
import json
import sys

TIMING_FIELDS = {"timing", "wall_time_s", "cpu_time_s", "peak_rss_mb"}


def diff(a, b, path, out):
    if len(out) >= 20:
        return
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in TIMING_FIELDS:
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
