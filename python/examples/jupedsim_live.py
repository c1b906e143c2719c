"""A JuPedSim crowd and crowdfit's learned behaviour stepping in one loop, closed on walking.

Every iteration passes the agents' positions to ``crowdfit.Fitter.advance``, then sets each
agent's desired speed to its own walking speed times its factor from
``fitter.speed_factors(ids)``, so people on the phone or talking walk as the training data
says they do.
JuPedSim writes its own trajectory file; the fitted actions are joined to it and written
as a JuPedSim SQLite file with the ``crowdfit_actions`` table, which the viewer plays
(``crowdfit render viewer OUT.sqlite --out viewer.html``).

    python examples/jupedsim_live.py [GRAPH.bin] [OUT.sqlite] [SECONDS]

Without a graph (or with ``-``) it builds one from ``training_scene()``: walkers in a
corridor who, now and then, make a phone call and walk at half their speed while on it.
"""

from __future__ import annotations

import os
import sys
import tempfile
from typing import Any, Dict, Optional

import numpy as np
import pandas as pd

import crowdfit


def training_scene(seconds: float = 300.0, seed: int = 1, fps: float = 25.0) -> pd.DataFrame:
    """An annotated table where phoning slows people down: walkers enter a 30 m corridor
    every 2 s at 1.1-1.4 m/s; each starts a call at random (one every 8 s of walking on
    average), lasting 3-8 s, and walks at half speed while on it."""
    rng = np.random.default_rng(seed)
    rows = []
    frames = int(seconds * fps)
    for k, start in enumerate(range(0, frames, int(2 * fps))):
        v = rng.uniform(1.1, 1.4)
        x, y = 0.0, rng.uniform(1.0, 4.0)
        call = 0
        f = start
        while x < 30.0 and f < frames:
            if call == 0 and rng.random() < 1.0 / (8.0 * fps):
                call = int(rng.uniform(3.0, 8.0) * fps)
            rows.append((f, f"w{k}", "person", x, y, "phone" if call else "none"))
            x += (0.5 * v if call else v) / fps
            call = max(call - 1, 0)
            f += 1
    return pd.DataFrame(rows, columns=["frame", "id", "kind", "x", "y", "action"])


def run(
    graph: crowdfit.Graph,
    out: str,
    seconds: float = 60.0,
    seed: int = 1,
    scratch: Optional[str] = None,
) -> Dict[str, Any]:
    """Simulates ``seconds`` of a 100 m x 8 m corridor fed from its left end (pairs side by
    side and people alone), with the fitter in the loop. Writes ``out`` (JuPedSim SQLite
    with the actions) and returns the table and JuPedSim's own trajectory file."""
    import jupedsim as jps
    import shapely

    scratch = scratch or tempfile.mkdtemp(prefix="crowdfit-live-")
    os.makedirs(scratch, exist_ok=True)
    raw = os.path.join(scratch, "jupedsim.sqlite")
    area = shapely.Polygon([(0, 0), (100, 0), (100, 8), (0, 8)])
    sim = jps.Simulation(
        model=jps.CollisionFreeSpeedModel(),
        geometry=area,
        trajectory_writer=jps.SqliteTrajectoryWriter(output_file=raw, every_nth_frame=4),
    )
    exit_id = sim.add_exit_stage([(98, 0), (100, 0), (100, 8), (98, 8)])
    journey = sim.add_journey(jps.JourneyDescription([exit_id]))
    dt = sim.delta_time()
    fitter = crowdfit.Fitter(graph, seed=seed)
    rng = np.random.default_rng(seed)
    base: Dict[int, float] = {}
    first: Optional[int] = None
    # Lanes 1.4 m apart; a pair walks 0.6 m apart at one speed.
    lanes = [1.0, 2.4, 3.8, 5.2, 6.6]
    spawn_every = int(round(1.2 / dt))
    record_every = 4  # JuPedSim's writer: every 4th iteration, 25 frames a second
    rows = []
    iterations = int(round(seconds / dt))
    for it in range(iterations):
        if it % spawn_every == 0:
            lane = lanes[(it // spawn_every) % len(lanes)]
            speed = float(rng.uniform(1.1, 1.4))
            pair = rng.random() < 0.6
            for dy in ([0.0, 0.6] if pair else [0.3]):
                a = sim.add_agent(
                    jps.CollisionFreeSpeedModelAgentParameters(
                        journey_id=journey,
                        stage_id=exit_id,
                        position=(0.6, lane + dy - 0.3),
                        desired_speed=speed,
                    )
                )
                if first is None:
                    first = a
                base[a - first + 1] = speed
        agents = list(sim.agents())
        # JuPedSim numbers agents across simulations of a process: the fitter (whose
        # agents draw from their own seeded streams) sees them from 1 in this one.
        ids = np.fromiter((a.id - first + 1 for a in agents), dtype=np.int64, count=len(agents))
        pos = np.array([a.position for a in agents], dtype=np.float64).reshape(-1, 2)
        step = fitter.advance(dt, ids, pos)
        factors = fitter.speed_factors(ids)
        for a, k, f in zip(agents, ids, factors):
            a.model.desired_speed = base[int(k)] * float(f)
        if it % record_every == 0:
            names = step.actions
            for k in range(len(ids)):
                rows.append((it // record_every, int(ids[k]), names[k], float(factors[k])))
        sim.iterate()
    acts = pd.DataFrame(rows, columns=["frame", "agent", "action", "speed_factor"])
    # JuPedSim's own output, with the actions joined by frame and agent.
    traj = crowdfit.read(raw)
    traj = traj.drop(columns=[c for c in ("target",) if c in traj.columns])
    traj["agent"] = traj["id"].str.lstrip("p").astype(int) - first + 1
    traj["id"] = "p" + traj["agent"].astype(str)
    table = traj.drop(columns=["action"]).merge(acts, on=["frame", "agent"], how="left")
    table["action"] = table["action"].fillna("none")
    table["speed_factor"] = table["speed_factor"].fillna(1.0)
    table["base_speed"] = table["agent"].map(base)
    crowdfit.write(table[["frame", "id", "kind", "x", "y", "action"]], out)
    return {"table": table, "jupedsim_file": raw, "out": out, "graph": graph}


def speeds(table: pd.DataFrame, fps: float = 25.0) -> pd.DataFrame:
    """Each agent-frame's speed in JuPedSim's output (over the next frame), over its own
    desired walking speed."""
    t = table.sort_values(["agent", "frame"]).copy()
    g = t.groupby("agent")
    dx, dy, df = g["x"].diff(-1), g["y"].diff(-1), g["frame"].diff(-1)
    t["speed"] = np.hypot(dx, dy) / (-df / fps)
    t = t[(df == -1) & (t.x > 3) & (t.x < 96)]
    t["relative_speed"] = t["speed"] / t["base_speed"]
    return t


def main() -> None:
    args = sys.argv[1:]
    out = args[1] if len(args) > 1 else "jupedsim_live.sqlite"
    seconds = float(args[2]) if len(args) > 2 else 60.0
    if args and args[0] != "-":
        graph = crowdfit.Graph.load(args[0])
    else:
        d = tempfile.mkdtemp(prefix="crowdfit-graph-")
        graph = crowdfit.preprocess(training_scene(), d)
    r = run(graph, out, seconds)
    s = speeds(r["table"])
    slow = s[s.speed_factor < 1]
    rest = s[s.speed_factor >= 1]
    print(f"wrote {out}: {r['table'].agent.nunique()} agents, {len(r['table'])} rows")
    print(s.groupby("action").agg(frames=("speed", "size"), speed_factor=("speed_factor", "mean"),
                                  relative_speed=("relative_speed", "mean")).to_string())
    if len(slow) and len(rest):
        print(
            f"slowed actions: relative speed {slow.relative_speed.mean():.3f} against "
            f"{rest.relative_speed.mean():.3f} for the others (factor {slow.speed_factor.mean():.3f})"
        )
    print(f"view it: crowdfit render viewer {out} --out viewer.html")


if __name__ == "__main__":
    main()
