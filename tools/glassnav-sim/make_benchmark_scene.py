#!/usr/bin/python3
"""Generates data/scenes/benchmark.json: the glass-rich floor of the simulation benchmark (subsec:exp_planning).

Six rooms (3 x 2) of ROOM x ROOM metres. The seven inner walls carry real glass windows, openings in frames that
the segmenter reports as glass (false positives), and plain doorways (not reported). The doorways alone connect
every room, so every method can reach every goal, but they sit at the walls' ends: a method that treats every
potential surface as an obstacle (non-contact) takes long detours. Wall B|E has no doorway at all.

Usage: make_benchmark_scene.py [OUT.json]   (default: data/scenes/benchmark.json next to this repository)
"""
import json
import os
import sys

ROOM = 7.0        # room edge [m]
HEIGHT = 2.6      # floor to ceiling [m]
WALL = 0.1        # wall thickness [m]
FRAME = 0.05      # pane frame width [m]
DOOR_TOP = 2.1    # doorway height [m]
GLASS_Z = (0.3, 2.3)    # sill and head of the glass windows: floor-to-near-ceiling glazing [m]
OPENING_Z = (0.5, 2.0)  # sill and head of the openings [m]

WALL_COLOR = [0.82, 0.8, 0.74]
INNER_COLOR = [0.6, 0.62, 0.7]

# Inner walls: (axis of the wall plane, its coordinate, span along the wall, features along the wall).
# Features: (kind, from, to, confidence) with kind glass | opening | door (a doorway has no pane).
R = ROOM
WALLS = [
    ("x", R, (0, R), [("door", 0.4, 1.8), ("glass", 2.3, 6.2, 0.92)]),                       # A|B
    ("x", R, (R, 2 * R), [("opening", R + 2.2, R + 3.7, 0.88), ("door", 2 * R - 1.9, 2 * R - 0.5)]),  # D|E
    ("x", 2 * R, (0, R), [("door", 0.4, 1.8), ("opening", 2.6, 4.1, 0.9)]),                  # B|C
    ("x", 2 * R, (R, 2 * R), [("glass", R + 0.5, R + 3.9, 0.9), ("door", R + 4.4, R + 5.8)]),  # E|F
    ("y", R, (0, R), [("door", 0.4, 1.8), ("glass", 2.3, 6.2, 0.93)]),                       # A|D
    ("y", R, (R, 2 * R), [("opening", R + 1.0, R + 2.5, 0.86), ("glass", R + 3.1, R + 6.4, 0.91)]),  # B|E
    ("y", R, (2 * R, 3 * R), [("glass", 2 * R + 0.6, 2 * R + 4.6, 0.9), ("door", 3 * R - 2.0, 3 * R - 0.6)]),  # C|F
]

FURNITURE = [  # (min, max, colour): tables, shelves, a column
    ([2.0, 0.0, 0.0], [4.0, 0.6, 1.8], [0.45, 0.3, 0.2]),
    ([8.5, 0.0, 0.0], [10.5, 0.5, 0.45], [0.5, 0.35, 0.25]),
    ([17.0, 1.5, 0.0], [18.2, 2.7, 0.9], [0.35, 0.45, 0.6]),
    ([3.0, 10.5, 0.0], [4.2, 11.7, 0.75], [0.5, 0.35, 0.25]),
    ([10.2, 10.2, 0.0], [10.7, 10.7, HEIGHT], [0.75, 0.75, 0.72]),
    ([19.5, 11.0, 0.0], [21.0, 14.0, 1.9], [0.45, 0.3, 0.2]),
]

START = [1.5, 1.5, 1.2]
GOALS = [
    [10.5, 3.0, 1.2],   # 0 B: A|B glass in the way
    [9.0, 11.0, 1.3],   # 1 E: through the B|E opening (or its glass)
    [3.5, 10.0, 1.0],   # 2 D: the D|E opening
    [3.5, 3.5, 1.4],    # 3 A: A|D glass in the way
    [17.5, 4.5, 1.2],   # 4 C: A|B (known), then the B|C opening
    [17.5, 10.5, 1.2],  # 5 F: C|F glass in the way
    [10.5, 9.5, 1.5],   # 6 E: E|F glass, its doorway close by
    [11.0, 2.0, 1.0],   # 7 B: B|E again
    [2.0, 12.0, 1.2],   # 8 D
    [18.0, 3.0, 1.3],   # 9 C: across the floor
]


def box(lo, hi, color):
    return {"min": [round(v, 4) for v in lo], "max": [round(v, 4) for v in hi], "color": color}


def wall_boxes(axis, c, span, features):
    """Opaque pieces of one wall: full-height pieces between features, lintels and sills around them."""
    out = []
    t0, t1 = c - WALL / 2, c + WALL / 2

    def piece(a, b, z0, z1):
        if b - a <= 1e-9 or z1 - z0 <= 1e-9:
            return
        if axis == "x":
            out.append(box([t0, a, z0], [t1, b, z1], INNER_COLOR))
        else:
            out.append(box([a, t0, z0], [b, t1, z1], INNER_COLOR))

    pos = span[0]
    for f in sorted(features, key=lambda f: f[1]):
        kind, a, b = f[0], f[1], f[2]
        if kind == "door":
            piece(pos, a, 0, HEIGHT)
            piece(a, b, DOOR_TOP, HEIGHT)
            pos = b
        else:  # the pane's own frame band covers [a - FRAME, b + FRAME] x [z0 - FRAME, z1 + FRAME]
            z0, z1 = GLASS_Z if kind == "glass" else OPENING_Z
            piece(pos, a - FRAME, 0, HEIGHT)
            piece(a - FRAME, b + FRAME, 0, z0 - FRAME)
            piece(a - FRAME, b + FRAME, z1 + FRAME, HEIGHT)
            pos = b + FRAME
    piece(pos, span[1], 0, HEIGHT)
    return out


def wall_panes(axis, c, features):
    out = []
    for f in features:
        if f[0] == "door":
            continue
        kind, a, b, conf = f
        z0, z1 = GLASS_Z if kind == "glass" else OPENING_Z
        if axis == "x":
            corners = [[c, a, z0], [c, b, z0], [c, b, z1], [c, a, z1]]
        else:
            corners = [[a, c, z0], [b, c, z0], [b, c, z1], [a, c, z1]]
        out.append({"corners": corners, "glass": kind == "glass", "frame": FRAME, "confidence": conf})
    return out


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out_path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "data", "scenes", "benchmark.json")
    X, Y = 3 * R, 2 * R
    boxes = [
        box([-0.5, -0.5, -0.1], [X + 0.5, Y + 0.5, 0.0], [0.55, 0.5, 0.45]),
        box([-0.5, -0.5, HEIGHT], [X + 0.5, Y + 0.5, HEIGHT + 0.1], [0.92, 0.92, 0.9]),
        box([-0.2, -0.5, 0.0], [0.0, Y + 0.5, HEIGHT], WALL_COLOR),
        box([X, -0.5, 0.0], [X + 0.2, Y + 0.5, HEIGHT], WALL_COLOR),
        box([0.0, -0.2, 0.0], [X, 0.0, HEIGHT], WALL_COLOR),
        box([0.0, Y, 0.0], [X, Y + 0.2, HEIGHT], WALL_COLOR),
    ]
    panes = []
    for axis, c, span, features in WALLS:
        boxes += wall_boxes(axis, c, span, features)
        panes += wall_panes(axis, c, features)
    boxes += [box(lo, hi, col) for lo, hi, col in FURNITURE]
    scene = {
        "name": "benchmark",
        "bounds": {"min": [0.0, 0.0, 0.0], "max": [X, Y, HEIGHT]},
        "boxes": boxes,
        "panes": panes,
        "start": START,
        "goals": GOALS,
    }
    with open(out_path, "w") as f:
        json.dump(scene, f, indent=1)
        f.write("\n")
    print(f"{out_path}: {len(boxes)} boxes, {len(panes)} panes, {len(GOALS)} goals")


if __name__ == "__main__":
    main()
