#!/usr/bin/python3
"""Lists the source files over the size limits of docs/CONTRIBUTING.md (issue 17): files over 400 lines
and function bodies over 60 lines (a definition starting in column 0, or column 2 inside a class in a
header, up to its closing brace in the same column). Exit 1 when any is over, 0 otherwise.

Usage: check_sizes.py [--files N] [--functions N] DIR...
"""
import os
import re
import sys

SKIP = re.compile(r"^\s*(namespace|struct|class|enum|union|extern|template\s*<[^>]*>\s*(struct|class))\b")


def functions(lines):
    """(name line, length) of each function body found."""
    out = []
    i = 0
    while i < len(lines):
        line = lines[i]
        indent = len(line) - len(line.lstrip(" "))
        if indent in (0, 2) and line.strip() and not line.lstrip().startswith(("//", "#", "}", "/*", "*")) \
                and not SKIP.match(line) and "(" in line:
            # the signature may span lines up to the opening brace
            j = i
            while j < len(lines) and not lines[j].rstrip().endswith("{") and not lines[j].rstrip().endswith(";") \
                    and j - i < 8:
                j += 1
            if j < len(lines) and lines[j].rstrip().endswith("{") and not lines[j].rstrip().endswith("= {"):
                close = " " * indent + "}"
                k = j + 1
                while k < len(lines) and not lines[k].startswith(close):
                    k += 1
                if k < len(lines) and lines[k].rstrip() in (close, close + ";"):
                    out.append((i + 1, k - j - 1, line.strip()))
                    i = k + 1
                    continue
        i += 1
    return out


def main(argv):
    file_limit, function_limit, dirs = 400, 60, []
    args = iter(argv[1:])
    for a in args:
        if a == "--files":
            file_limit = int(next(args))
        elif a == "--functions":
            function_limit = int(next(args))
        else:
            dirs.append(a)
    over = 0
    for d in dirs:
        for root, _, names in os.walk(d):
            for n in sorted(names):
                if not n.endswith((".cpp", ".hpp")):
                    continue
                p = os.path.join(root, n)
                lines = open(p, encoding="utf-8").read().split("\n")
                if len(lines) > file_limit:
                    print(f"{p}: {len(lines)} lines")
                    over += 1
                for at, length, sig in functions(lines):
                    if length > function_limit:
                        print(f"{p}:{at}: {length}-line function: {sig[:90]}")
                        over += 1
    print(f"{over} over the limits ({file_limit} lines per file, {function_limit} per function)")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
