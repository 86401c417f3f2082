#!/usr/bin/python3
"""Writes docs/SIMULATION.md from docs/SIMULATION.md.in and the committed benchmark results.

    /usr/bin/python3 scripts/make_simulation_doc.py          # write docs/SIMULATION.md
    /usr/bin/python3 scripts/make_simulation_doc.py --check  # exit 1 when docs/SIMULATION.md is stale

The results are the `summary.json` files that `glassnav-sim --benchmark` writes, committed as
docs/results/benchmark.json (scripts/run: the bundled scene) and docs/results/protocol.json (the protocol,
docs/SIMULATION.md "Protocol"). Placeholders in the template:

    {{NAME.markdown.KEY}}     a table or line as the tool printed it (KEY: title, seeds, table, intervals,
                              ratios, time)
    {{NAME.value.PATH|FMT}}   a number of the JSON (PATH: dotted keys, e.g. wall_time_s), printf format
    {{NAME.families}}         the paired ratios and outcomes per scene family (protocol runs only)
"""
import argparse
import json
import os
import re
import sys
from collections import defaultdict

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def label(run):
    return run["method"] + (f" ({run['policy']})" if run["policy"] else "")


def family(scene):
    # randomScene names its scenes FAMILY_SEED (the room family: random_SEED).
    name = scene.rsplit("_", 1)[0]
    return "room" if name == "random" else name


def families_table(results):
    """Per family: goals reached and collisions per method, and proposed/baseline paired per goal."""
    by_case = defaultdict(dict)
    for run in results["runs"]:
        by_case[run["case"]][label(run)] = run
    fam_of = {i: family(c["scene"]) for i, c in enumerate(results["cases"])}
    methods = [label(r) for r in results["runs"] if r["case"] == results["runs"][0]["case"]]
    out = ["| Family | Cases | " + " | ".join(f"{m}: reached, collisions" for m in methods) +
           " | paper / non-contact: duration, path | paper / contact-based: duration, path, contacts"
           " | smart / non-contact: duration, path | smart / contact-based: duration, path, contacts |",
           "|---|---:|" + "---:|" * (len(methods) + 4)]
    for fam in sorted(set(fam_of.values())):
        cases = [c for c in by_case if fam_of[c] == fam]
        cells = [fam, str(len(cases))]
        for m in methods:
            runs = [by_case[c][m] for c in cases if m in by_case[c]]
            reached = sum(r["goals_reached"] for r in runs)
            goals = sum(r["goals"] for r in runs)
            cells.append(f"{reached}/{goals}, {sum(r['collisions'] for r in runs)}")
        for policy in ("paper", "smart"):
            for base, quantities in (("non-contact", ("duration_s", "path_length_m")),
                                     ("contact-based", ("duration_s", "path_length_m", "contacts"))):
                parts = []
                for q in quantities:
                    num = den = 0.0
                    for c in cases:
                        a, b = by_case[c].get(f"proposed ({policy})"), by_case[c].get(base)
                        if not a or not b:
                            continue
                        for k, (ra, rb) in enumerate(zip(a["per_goal"]["reached"], b["per_goal"]["reached"])):
                            if ra and rb:
                                num += a["per_goal"][q][k]
                                den += b["per_goal"][q][k]
                    parts.append(f"{num / den:.2f}" if den > 0 else "-")
                cells.append(", ".join(parts))
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def lookup(data, path):
    for key in path.split("."):
        data = data[int(key)] if isinstance(data, list) else data[key]
    return data


def render(template, results):
    def substitute(match):
        name, kind, rest = match.group(1), match.group(2), match.group(3)
        if name not in results:
            raise SystemExit(f"make_simulation_doc: no results named '{name}' (docs/results/{name}.json)")
        data = results[name]
        if kind == "markdown":
            return data["markdown"][rest].rstrip("\n")
        if kind == "families":
            return families_table(data).rstrip("\n")
        path, _, fmt = rest.partition("|")
        return (fmt or "%s") % lookup(data, path)

    return re.sub(r"\{\{(\w+)\.(markdown|value|families)\.?([^}]*)\}\}", substitute, template)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 when docs/SIMULATION.md is stale")
    args = parser.parse_args()
    results = {}
    for name in ("benchmark", "protocol"):
        path = os.path.join(ROOT, "docs", "results", name + ".json")
        if os.path.exists(path):
            with open(path) as f:
                results[name] = json.load(f)
    with open(os.path.join(ROOT, "docs", "SIMULATION.md.in")) as f:
        text = render(f.read(), results)
    target = os.path.join(ROOT, "docs", "SIMULATION.md")
    if args.check:
        with open(target) as f:
            if f.read() != text:
                print("docs/SIMULATION.md is stale: run /usr/bin/python3 scripts/make_simulation_doc.py", file=sys.stderr)
                return 1
        print("docs/SIMULATION.md matches its template and docs/results/")
        return 0
    with open(target, "w") as f:
        f.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
