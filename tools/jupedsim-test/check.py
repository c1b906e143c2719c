"""Loads a crowdfit-written JuPedSim file with PedPy and compares it with the original.

    python check.py FITTED.sqlite ORIGINAL.sqlite

Prints one JSON object; exits 1 with a message when PedPy cannot read it or it differs.
"""
import json
import pathlib
import sqlite3
import sys

import pedpy

fitted, original = map(pathlib.Path, sys.argv[1:3])
a = pedpy.load_trajectory_from_jupedsim_sqlite(trajectory_file=fitted)
b = pedpy.load_trajectory_from_jupedsim_sqlite(trajectory_file=original)
area = pedpy.load_walkable_area_from_jupedsim_sqlite(trajectory_file=fitted)
da, db = a.data, b.data
if a.frame_rate != b.frame_rate:
    sys.exit(f"frame rates differ: {a.frame_rate} against {b.frame_rate}")
if len(da) != len(db):
    sys.exit(f"{len(da)} rows against {len(db)}")
m = da.merge(db, on=["frame", "id"], suffixes=("_a", "_b"))
if len(m) != len(db):
    sys.exit(f"only {len(m)} of {len(db)} (frame, id) pairs in common")
dx = float(((m.x_a - m.x_b) ** 2 + (m.y_a - m.y_b) ** 2).pow(0.5).max())
if dx > 1e-6:
    sys.exit(f"positions moved by up to {dx} m")
inside = int(sum(area.polygon.covers(p) for p in a.data.point))
con = sqlite3.connect(fitted)
actions = con.execute("select count(*), count(distinct action) from crowdfit_actions").fetchone()
# PedPy computes with it: individual speeds over the whole trajectory.
speed = pedpy.compute_individual_speed(traj_data=a, frame_step=5)
print(json.dumps({
    "rows": len(da), "people": int(da.id.nunique()), "fps": a.frame_rate,
    "max_position_difference_m": dx, "points_in_walkable_area": inside,
    "action_rows": actions[0], "actions": actions[1],
    "mean_speed_mps": float(speed.speed.mean()),
}))
