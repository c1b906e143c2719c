"""The live JuPedSim loop of examples/jupedsim_live.py, 60 simulated seconds."""

import importlib.util
import os
import sqlite3
import subprocess

import numpy as np
import pytest

import crowdfit

HERE = os.path.dirname(os.path.abspath(__file__))


def load_example():
    path = os.path.join(HERE, "..", "examples", "jupedsim_live.py")
    spec = importlib.util.spec_from_file_location("jupedsim_live", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_live_jupedsim_loop_slows_the_agents_by_the_factor(tmp_path):
    pytest.importorskip("jupedsim")
    live = load_example()
    graph = crowdfit.preprocess(live.training_scene(), tmp_path / "g")
    assert graph.walking("phone")["speed_ratio"] < 0.7
    out = str(tmp_path / "live.sqlite")
    r = live.run(graph, out, seconds=60.0, seed=1, scratch=str(tmp_path))
    table = r["table"]
    people = table.agent.nunique()
    assert people >= 40, people
    acting = table[table.action != "none"]
    assert len(acting) / len(table) > 0.05, "the agents get actions"
    s = live.speeds(table)
    slow = s[s.speed_factor < 0.97]
    rest = s[s.speed_factor >= 0.999]
    assert len(slow) > 500 and len(rest) > 500, (len(slow), len(rest))
    factor = slow.speed_factor.mean()
    observed = slow.relative_speed.mean() / rest.relative_speed.mean()
    print(f"factor {factor:.3f}, observed {observed:.3f}, over {len(slow)} agent-frames")
    assert observed < 0.97, "measurably slower"
    assert abs(observed / factor - 1) <= 0.2, (observed, factor)
    # The file carries the actions and reads back.
    con = sqlite3.connect(out)
    assert con.execute("select count(*) from crowdfit_actions").fetchone()[0] > 0
    back = crowdfit.read(out)
    assert (back.action != "none").any()
    # The viewer plays it (the crowdfit binary, handed over by the Rust test that runs
    # this suite).
    exe = os.environ.get("CROWDFIT_BIN")
    if exe is None:
        pytest.skip("CROWDFIT_BIN is not set: the viewer check needs the crowdfit binary")
    html = tmp_path / "live.html"
    subprocess.run([exe, "-q", "render", "viewer", out, "--out", str(html)], check=True)
    page = html.read_text()
    assert "phone" in page and len(page) > 10_000


def test_live_loop_is_deterministic(tmp_path):
    pytest.importorskip("jupedsim")
    live = load_example()
    graph = crowdfit.preprocess(live.training_scene(seconds=120), tmp_path / "g")
    a = live.run(graph, str(tmp_path / "a.sqlite"), seconds=8.0, seed=3, scratch=str(tmp_path / "a"))
    b = live.run(graph, str(tmp_path / "b.sqlite"), seconds=8.0, seed=3, scratch=str(tmp_path / "b"))
    assert a["table"].equals(b["table"])
