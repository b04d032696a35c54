#!/usr/bin/env python3
"""Independent reference check of an exported robot map: read it as ROS map_server does and say how
many of its occupied cells lie within one cell of a wall of the ground-truth floor plan.

Nothing here comes from emss: PyYAML reads the YAML, Pillow the PGM, numpy does the rest, following
map_server's documented rules (nav2 map_io): shade = pixel / max, occ = 1 - shade (shade if negate),
occupied if occ > occupied_thresh, free if occ < free_thresh, else unknown; pixel (col, row), row 0 at
the image's top, has its centre at origin + ((col + 0.5) * res, (height - row - 0.5) * res) in the
y-up world.

The robot map's frame is the emulator's floor frame (mm from the floor plan image's top-left corner,
y down) flipped to y up: world (X, Y) m is floor (1000 X, -1000 Y) mm. The floor plan is itself a
map_server map; only its pixels are used (its own origin does not move the emulator's world).

Usage (a venv with PyYAML, numpy and Pillow):
  python3 -m venv /tmp/venv && /tmp/venv/bin/pip install pyyaml numpy pillow
  /tmp/venv/bin/python core-rs/sim/scripts/map_server_reference.py \
      core-rs/sim/tests/fixtures/map_server/robot_map.yaml core-rs/sim/tests/fixtures/map_server/l_room.yaml \
      > core-rs/sim/tests/fixtures/map_server/reference.json
`cargo test -p emss-sim --test map_files` compares its own reading of the same files with that output.
"""
import json
import os
import sys

import numpy as np
import yaml
from PIL import Image


def load_map_server(yaml_path):
    with open(yaml_path) as f:
        meta = yaml.safe_load(f)
    image_path = os.path.join(os.path.dirname(yaml_path), meta["image"])
    img = Image.open(image_path)
    max_value = 65535.0 if img.mode.startswith("I;16") else 255.0
    shade = np.asarray(img.convert("L") if img.mode not in ("L", "I;16", "I;16B") else img, dtype=np.float64) / max_value
    occ = shade if int(meta["negate"]) else 1.0 - shade
    occupied = occ > float(meta["occupied_thresh"])
    free = occ < float(meta["free_thresh"])
    return meta, occupied, free


def main():
    robot_yaml, truth_yaml = sys.argv[1], sys.argv[2]
    meta, occupied, free = load_map_server(robot_yaml)
    res = float(meta["resolution"])
    ox, oy = float(meta["origin"][0]), float(meta["origin"][1])
    h, w = occupied.shape
    rows, cols = np.nonzero(occupied)
    xs = ox + (cols + 0.5) * res
    ys = oy + (h - rows - 0.5) * res

    tmeta, t_occ, _ = load_map_server(truth_yaml)
    t_res_mm = float(tmeta["resolution"]) * 1000.0
    th, tw = t_occ.shape
    t_rows, t_cols = np.nonzero(t_occ)
    t_x = (t_cols + 0.5) * t_res_mm
    t_y = (t_rows + 0.5) * t_res_mm

    cell_mm = res * 1000.0
    within = 0
    for x, y in zip(xs * 1000.0, -ys * 1000.0):
        # Within one cell: a truth wall pixel inside the 3 x 3 cells centred on this one.
        near = (np.abs(t_x - x) <= 1.5 * cell_mm) & (np.abs(t_y - y) <= 1.5 * cell_mm)
        within += bool(near.any())
    n = int(len(xs))
    out = {
        "robot_map": os.path.basename(robot_yaml),
        "floor_plan": os.path.basename(truth_yaml),
        "resolution_m": res,
        "size_px": [int(w), int(h)],
        "occupied_cells": n,
        "free_cells": int(free.sum()),
        "within_one_cell": int(within),
        "share_within_one_cell": within / n if n else 0.0,
        "occupied_world_m": [[round(float(x), 9), round(float(y), 9)] for x, y in zip(xs, ys)],
    }
    json.dump(out, sys.stdout, indent=1)
    sys.stdout.write("\n")
    return 0 if n and within / n >= 0.95 else 1


if __name__ == "__main__":
    sys.exit(main())
