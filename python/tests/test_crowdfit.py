"""The crowdfit Python package: every function, DataFrame round trips and bad input.

Run after `pip install ./python`: `python -m pytest python/tests`.
"""

import os
import sqlite3

import numpy as np
import pandas as pd
import pytest

import crowdfit


@pytest.fixture(scope="module")
def train() -> pd.DataFrame:
    return crowdfit.storefront(seconds=120, seed=1)


@pytest.fixture(scope="module")
def graph(train, tmp_path_factory) -> crowdfit.Graph:
    return crowdfit.preprocess(train, tmp_path_factory.mktemp("g"))


@pytest.fixture(scope="module")
def held() -> pd.DataFrame:
    return crowdfit.storefront(seconds=40, seed=2)


def test_storefront_is_a_tagged_table(train):
    assert list(train.columns[:6]) == ["frame", "id", "kind", "x", "y", "action"]
    people = train[train.kind == "person"]
    assert people.id.nunique() > 10
    assert (train.kind == "poi").any()
    acting = people[people.action != "none"]
    assert 0.05 < len(acting) / len(people) < 0.95
    # The same seed, the same scene; another, another.
    pd.testing.assert_frame_equal(train, crowdfit.storefront(seconds=120, seed=1))
    assert not train.equals(crowdfit.storefront(seconds=120, seed=3))


@pytest.mark.parametrize("ext", ["csv", "ndjson", "sqlite"])
def test_write_then_read_round_trips(train, tmp_path, ext):
    path = tmp_path / f"scene.{ext}"
    crowdfit.write(train, path)
    back = crowdfit.read(path)
    people = train[train.kind == "person"]
    got = back[back.kind == "person"]
    assert len(got) == len(people)
    if ext == "csv":
        m = people.merge(got, on=["frame", "id"], suffixes=("", "_b"))
        assert len(m) == len(people)
        assert np.allclose(m.x, m.x_b, atol=1e-6) and np.allclose(m.y, m.y_b, atol=1e-6)
        assert (m.action == m.action_b).all()
        assert set(back[back.kind == "poi"].id) == set(train[train.kind == "poi"].id)
    else:
        # The other formats number people; TrajNet++ keeps millimetres.
        assert np.allclose(np.sort(got.x.to_numpy()), np.sort(people.x.to_numpy()), atol=1e-3)


def test_graph_load_bytes_actions_fps_walking(graph, tmp_path_factory, train):
    assert graph.actions[0] == "none"
    assert "phone" in graph.actions and "talk_left" in graph.actions
    assert graph.fps == 25.0
    w = graph.walking("phone")
    assert set(w) == {
        "frames",
        "mean_speed_mps",
        "speed_ratio",
        "stop_share",
        "facing",
        "facing_by_chance",
        "stop_chance",
        "walk_factor",
    }
    assert 0.0 < w["speed_ratio"] < 2.0 and w["frames"] > 0
    assert 0.0 <= w["stop_chance"] <= 1.0
    # An action is a name or an id (its index in graph.actions), never anything else.
    assert graph.walking(graph.actions.index("phone")) == w
    assert graph.walking(0)["walk_factor"] == 1.0
    with pytest.raises(crowdfit.CrowdfitError, match="unknown action id"):
        graph.walking(len(graph.actions))
    with pytest.raises(TypeError, match="name .* or an id"):
        graph.walking(1.5)
    d = tmp_path_factory.mktemp("g2")
    g = crowdfit.preprocess([train], d)
    path = os.path.join(d, "graph.bin")
    again = crowdfit.Graph.load(path)
    from_bytes = crowdfit.Graph.from_bytes(open(path, "rb").read())
    assert again.actions == from_bytes.actions == g.actions == graph.actions
    with pytest.raises(crowdfit.CrowdfitError, match="unknown action"):
        graph.walking("juggle")


def test_preprocess_takes_paths_and_caches(train, tmp_path):
    src = tmp_path / "train.csv"
    crowdfit.write(train, src)
    out = tmp_path / "g"
    g = crowdfit.preprocess(str(src), out)
    first = os.path.getmtime(out / "graph.bin")
    g2 = crowdfit.preprocess([src], out)
    assert os.path.getmtime(out / "graph.bin") == first, "an up-to-date graph is not rebuilt"
    assert g.actions == g2.actions


def test_fit_tags_every_row_and_is_deterministic(graph, held):
    held = held.assign(note=np.arange(len(held)))
    a = crowdfit.fit(graph, held, seed=4)
    b = crowdfit.fit(graph, held, seed=4)
    c = crowdfit.fit(graph, held, seed=5)
    pd.testing.assert_frame_equal(a, b)
    assert not a.action.equals(c.action)
    assert {"frame", "id", "kind", "x", "y", "action", "target", "note"} <= set(a.columns)
    people = a[a.kind == "person"]
    assert len(people) == (held.kind == "person").sum()
    assert set(people.action) <= set(graph.actions)
    assert (people.action != "none").any()
    # A talk is aimed at someone present at that frame.
    talks = people[people.action.str.startswith("talk")]
    assert (talks.target != "").all()
    present = set(zip(people.frame, people.id))
    assert all((f, t) in present for f, t in zip(talks.frame, talks.target))
    # The carried column came along with its row.
    m = a.dropna(subset=["note"]).merge(held, on=["frame", "id"], suffixes=("", "_in"))
    assert (m.note == m.note_in).all() and len(m) > 0
    for method in ("random", "random-vm", "prior"):
        r = crowdfit.fit(graph, held, method=method)
        assert len(r) == len(a)


def test_evaluate_gives_the_eval_figures(graph, held, tmp_path):
    fitted = crowdfit.fit(graph, held, seed=1)
    e = crowdfit.evaluate(held, fitted)
    for key in ("tv_distance", "mean_length_error", "thin_air_rate", "instance_ratio", "context_tv"):
        assert 0.0 <= e[key] < 2.0, (key, e[key])
    assert e["tv_distance"] > 0 and 0.5 < e["instance_ratio"] < 2.0
    contexts = {c["frames"]: c for c in e["contexts"]}
    assert contexts and all(0 <= c["none_truth"] <= 1 for c in contexts.values())
    assert "phone" in {a["action"] for a in e["truth"]["actions"]}
    path = tmp_path / "fitted.csv"
    crowdfit.write(fitted, path)
    assert crowdfit.evaluate(held, path) == e
    itself = crowdfit.evaluate(held, held)
    assert itself["tv_distance"] == 0.0 and itself["context_tv"] == 0.0
    assert itself["instance_ratio"] == 1.0


def ring(n, t):
    """n agents walking along the sidewalk at 1.2 m/s, in pairs side by side."""
    ids = np.arange(n, dtype=np.int64) + 100
    x = (np.arange(n) // 2) * 1.5 + 1.2 * t
    y = 1.0 + 0.6 * (np.arange(n) % 2)
    return ids, np.stack([x % 24.0, y], axis=1)


def acting_share(f, frames=300):
    """The share of agent-frames with an action over `frames` steps of the ring."""
    acting = total = 0
    for k in range(frames):
        ids, pos = ring(12, k * 0.04)
        s = f.advance(0.04, ids, pos)
        acting += int((s.action_ids != 0).sum())
        total += len(ids)
    return acting / total


def test_every_setting_of_the_runtime_is_a_fitter_argument(graph):
    # The same names as FitterParams and CfParams (docs/runtime.md, "One face").
    base = acting_share(crowdfit.Fitter(graph, seed=6))
    assert base > 0.0
    # A large W_none makes actions rarer; a graph's baseline method changes the tags.
    assert acting_share(crowdfit.Fitter(graph, seed=6, none_weight=50.0)) < base
    f = crowdfit.Fitter(
        graph,
        seed=6,
        method="random-vm",
        decide_every=5,
        max_catch_up_s=1.0,
        kernel_query="exact",
        infer_companions=False,
    )
    assert 0.0 < acting_share(f) < 1.0
    assert acting_share(crowdfit.Fitter(graph, seed=6, kernel_query="table")) == base
    with pytest.raises(crowdfit.CrowdfitError, match="unknown kernel query"):
        crowdfit.Fitter(graph, kernel_query="fast")
    with pytest.raises(crowdfit.CrowdfitError):
        crowdfit.Fitter(graph, max_catch_up_s=0.0)
    with pytest.raises(crowdfit.CrowdfitError):
        crowdfit.Fitter(graph, none_weight=-1.0)


def test_fitter_advance_steps_arrays_aligned_with_ids(graph):
    f = crowdfit.Fitter(graph, seed=3, explain=True)
    g = crowdfit.Fitter(graph, seed=3)
    rng = np.random.default_rng(0)
    seen = set()
    events = 0
    for k in range(400):
        ids, pos = ring(12, k * 0.04)
        s = f.advance(0.04, ids, pos)
        # The same crowd in another order gives each agent the same tag.
        perm = rng.permutation(len(ids))
        t = g.advance(0.04, ids[perm], pos[perm])
        assert s.action_ids.shape == (12,) and s.action_ids.dtype == np.uint16
        assert (t.action_ids == s.action_ids[perm]).all()
        assert (t.targets == s.targets[perm]).all()
        assert s.targets.shape == s.target_kinds.shape == (12,)
        # No target: kind 0 and id 0, as in C.
        assert (s.targets[s.target_kinds == 0] == 0).all()
        seen.update(s.actions)
        events += len(s.events)
        for agent, action, target, kind in s.events:
            assert agent in set(ids.tolist()) and action in graph.actions
            assert kind in ("started", "ended")
    assert len(seen) > 1 and events > 0
    assert f.time == pytest.approx(400 * 0.04)
    sf = f.speed_factors(np.array([100, 99999]))
    assert sf.shape == (2,) and sf[1] == 1.0
    ex = f.explain(100)
    assert ex is not None and "candidates" in ex
    assert g.explain(100) is None


def test_set_weight_zero_stops_an_action(graph):
    f = crowdfit.Fitter(graph, seed=2)
    f.set_weight("phone", 0.0)
    for k in range(300):
        ids, pos = ring(10, k * 0.04)
        s = f.advance(0.04, ids, pos)
        assert "phone" not in set(s.actions)
    f.set_weight("phone", 2.0, agent=100)


def test_set_detail_off_keeps_tags_going_and_refuses_bad_levels(graph):
    f = crowdfit.Fitter(graph, seed=4, refresh_s=1.0)
    g = crowdfit.Fitter(graph, seed=4, refresh_s=1.0)
    ids, _ = ring(12, 0.0)
    # Half the crowd off for 20 s, then back; the other half reduced to a look a second.
    g.set_detail(ids[::2], "reduced", 1.0)
    acting_off = 0
    for k in range(1000):
        if k == 250:
            g.set_detail(ids[1::2], "off")
        if k == 750:
            g.set_detail(ids[1::2], "full")
        ids, pos = ring(12, k * 0.04)
        s = f.advance(0.04, ids, pos)
        t = g.advance(0.04, ids, pos)
        assert t.action_ids.shape == s.action_ids.shape
        if 300 <= k < 750:
            off = t.action_ids[1::2]
            acting_off += int((off != 0).sum())
            # An agent off names no target.
            assert (t.target_kinds[1::2] == 0).all()
    assert acting_off > 0, "actions go on while off"
    with pytest.raises(crowdfit.CrowdfitError, match="level of detail"):
        g.set_detail(ids[:1], "sometimes")
    with pytest.raises(crowdfit.CrowdfitError, match="reduced"):
        g.set_detail(ids[:1], "reduced", -1.0)
    with pytest.raises(crowdfit.CrowdfitError, match="refresh"):
        crowdfit.Fitter(graph, refresh_s=0.0)


def test_set_group_makes_companions_and_talk_goes_to_them(graph, train):
    # The training's parties come through as its group column, so the graph learned
    # companions; the pairs of the ring are groups, and every talk is toward the partner.
    assert "group" in train.columns and (train.group != "").any()
    f = crowdfit.Fitter(graph, seed=5)
    ids, _ = ring(12, 0.0)
    for k in range(0, 12, 2):
        f.set_group(ids[k : k + 2], k)
    talk = 0
    for k in range(1500):
        ids, pos = ring(12, k * 0.04)
        s = f.advance(0.04, ids, pos)
        for a, t, kind, name in zip(ids, s.targets, s.target_kinds, s.actions):
            if name.startswith("talk"):
                talk += 1
                assert kind == 1 and t == (a ^ 1), (a, t, kind, name)
    assert talk > 0
    f.set_group(ids[:2], None)
    with pytest.raises(crowdfit.CrowdfitError):
        f.set_group(np.array([-1]), 3)


def test_bad_input_raises_clear_errors(graph, tmp_path):
    f = crowdfit.Fitter(graph)
    ids, pos = ring(4, 0.0)
    with pytest.raises(crowdfit.CrowdfitError, match="shape"):
        f.advance(0.04, ids, pos[:3])
    with pytest.raises(crowdfit.CrowdfitError, match="shape"):
        f.advance(0.04, ids, pos.ravel())
    bad = pos.copy()
    bad[1, 0] = np.nan
    with pytest.raises(crowdfit.CrowdfitError, match="non-finite|finite"):
        f.advance(0.04, ids, bad)
    with pytest.raises(crowdfit.CrowdfitError, match="twice"):
        f.advance(0.04, np.array([1, 1, 2, 3]), pos)
    with pytest.raises(crowdfit.CrowdfitError, match="negative"):
        f.advance(0.04, -ids, pos)
    with pytest.raises(crowdfit.CrowdfitError):
        f.advance(-1.0, ids, pos)
    # After the errors the fitter still works.
    assert f.advance(0.04, ids, pos).action_ids.shape == (4,)
    with pytest.raises(crowdfit.CrowdfitError, match="unknown action"):
        f.set_weight("juggle", 1.0)
    with pytest.raises(crowdfit.CrowdfitError, match="weight"):
        f.set_weight("phone", -1.0)
    f.set_weight(graph.actions.index("phone"), 2.0)
    with pytest.raises(crowdfit.CrowdfitError, match="unknown action id"):
        f.set_weight(999, 1.0)
    with pytest.raises(FileNotFoundError, match="no such file"):
        crowdfit.read(tmp_path / "missing.csv")
    with pytest.raises(FileNotFoundError):
        crowdfit.Graph.load(tmp_path / "missing.bin")
    with pytest.raises(crowdfit.CrowdfitError, match="unknown format"):
        crowdfit.read(tmp_path, format="xls")
    with pytest.raises(crowdfit.CrowdfitError, match="lacks the column"):
        crowdfit.fit(graph, pd.DataFrame({"frame": [0], "id": ["a"]}))
    with pytest.raises(crowdfit.CrowdfitError, match="unknown method"):
        crowdfit.Fitter(graph, method="magic")
    with pytest.raises(crowdfit.CrowdfitError):
        crowdfit.Graph.from_bytes(b"not a graph")
    junk = tmp_path / "junk.csv"
    junk.write_text("frame,id,kind,x,y,action\n0,a,person,zero,1,\n")
    with pytest.raises(crowdfit.CrowdfitError, match="junk.csv"):
        crowdfit.read(junk)
    with pytest.raises(TypeError):
        crowdfit.fit("graph.bin", pd.DataFrame())


def test_pedpy_round_trip(train):
    pedpy = pytest.importorskip("pedpy")
    people = train[train.kind == "person"]
    traj = crowdfit.to_pedpy(train)
    assert isinstance(traj, pedpy.TrajectoryData)
    assert len(traj.data) == len(people) and traj.frame_rate == 25.0
    back = crowdfit.from_pedpy(traj)
    assert len(back) == len(people) and set(back.action) == {"none"}
    assert np.allclose(np.sort(back.x.to_numpy()), np.sort(people.x.to_numpy()))
    speed = pedpy.compute_individual_speed(traj_data=traj, frame_step=5)
    assert 0.3 < float(speed.speed.mean()) < 2.5


def test_jupedsim_sqlite_carries_the_actions(graph, held, tmp_path):
    fitted = crowdfit.fit(graph, held, seed=1)
    path = tmp_path / "fitted.sqlite"
    crowdfit.write(fitted, path)
    con = sqlite3.connect(path)
    n = con.execute("select count(*) from crowdfit_actions").fetchone()[0]
    assert n > 0
    back = crowdfit.read(path)
    assert (back.action != "none").any()


def test_bench_runs_and_prints_its_table():
    import subprocess
    import sys

    here = os.path.dirname(os.path.abspath(__file__))
    bench = os.path.join(here, "..", "bench.py")
    out = subprocess.run(
        [sys.executable, bench, "--quick"], capture_output=True, text=True, check=True
    ).stdout
    rows = [l for l in out.splitlines() if l.startswith("| 200 |")]
    assert len(rows) == 1, out
    ratio = float(rows[0].strip("|").split("|")[-1])
    assert ratio > 0


def test_the_matplotlib_recipe_draws_its_picture(tmp_path):
    import subprocess
    import sys

    pytest.importorskip("matplotlib")
    here = os.path.dirname(os.path.abspath(__file__))
    script = os.path.join(here, "..", "examples", "shares.py")
    out = subprocess.run(
        [sys.executable, script, "shares.png"],
        capture_output=True,
        text=True,
        check=True,
        cwd=tmp_path,
    ).stdout
    assert "59 seconds" in out, out
    with open(tmp_path / "shares.png", "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"


def test_ids_must_be_whole_and_in_range(graph):
    """Issue 38, item 8: float ids ran truncated; NaN, 1e20 and 2^63 were all reported as
    id -9223372036854775808; POI positions of the wrong shape were reshaped."""
    f = crowdfit.Fitter(graph)
    ids, pos = ring(3, 0.0)
    with pytest.raises(crowdfit.CrowdfitError, match=r"whole numbers: ids\[0\] is 1.5"):
        f.advance(0.04, [1.5, 2.5, 3.5], pos)
    for bad, shown in [(np.nan, "nan"), (1e20, "1e\\+20")]:
        with pytest.raises(crowdfit.CrowdfitError, match=f"ids\\[1\\] is {shown}"):
            f.advance(0.04, np.array([1.0, bad, 3.0]), pos)
    with pytest.raises(crowdfit.CrowdfitError, match="beyond the largest id"):
        f.advance(0.04, np.array([1, 2**63, 3], dtype=np.uint64), pos)
    with pytest.raises(crowdfit.CrowdfitError, match="must be integers"):
        f.advance(0.04, np.array(["a", "b", "c"]), pos)
    with pytest.raises(crowdfit.CrowdfitError, match=r"shape \(3, 2\)"):
        f.advance(0.04, ids, pos, pois=(np.array([7, 8, 9]), np.zeros((2, 3))))
    # Whole floats are ids.
    step = f.advance(0.04, ids.astype(np.float64), pos)
    assert step.action_ids.shape == (3,)
    with pytest.raises(crowdfit.CrowdfitError, match="whole numbers"):
        f.explain(1.5)


def test_dataframe_errors_name_the_row_and_value(graph, held):
    """Issue 38, item 9: whole-float frames were refused naming 0.0; a NaN at row 300
    was blamed on line 6; a column of pandas strings raised numpy's TypeError."""
    df = held.copy()
    df["frame"] = df["frame"].astype(float)
    fitted = crowdfit.fit(graph, df)
    assert len(fitted) == len(held)
    half = held.copy()
    half["frame"] = half["frame"].astype(float)
    half.loc[half.index[5], "frame"] = 0.5
    with pytest.raises(crowdfit.CrowdfitError, match="frame.*row 5 .* is 0.5"):
        crowdfit.fit(graph, half)
    nan = held.copy()
    nan.loc[nan.index[300], "x"] = np.nan
    with pytest.raises(crowdfit.CrowdfitError, match="column x.*row 300 "):
        crowdfit.fit(graph, nan)
    text = held.copy()
    text["x"] = text["x"].astype(str).astype("string")
    with pytest.raises(crowdfit.CrowdfitError, match="column x must be numeric"):
        crowdfit.fit(graph, text)


def test_a_fitter_shared_between_threads_says_it_belongs_to_one(graph):
    """Issue 38, item 10: 3 of 4 calls from other threads raised "Already borrowed"."""
    import threading

    f = crowdfit.Fitter(graph)
    ids, pos = ring(200, 0.0)
    inside = threading.Event()
    leave = threading.Event()
    # Hold the fitter from one thread, as a long call would.
    def hold():
        with f._owned():
            inside.set()
            leave.wait(10)

    t = threading.Thread(target=hold)
    t.start()
    inside.wait(10)
    try:
        with pytest.raises(crowdfit.CrowdfitError, match="belongs to one thread"):
            f.advance(0.04, ids, pos)
    finally:
        leave.set()
        t.join()
    assert f.advance(0.04, ids, pos).action_ids.shape == (200,)


def test_snapshot_and_restore_continue_exactly(graph):
    """Issue 38, item 11: Python had no save and restore (Rust and C do)."""
    ids, _ = ring(6, 0.0)
    a = crowdfit.Fitter(graph, seed=4)
    for k in range(50):
        a.advance(0.04, ids, ring(6, 0.05 * k)[1])
    data = a.snapshot()
    b = crowdfit.Fitter.restore(graph, data)
    assert b.time == a.time
    for k in range(50, 150):
        pos = ring(6, 0.05 * k)[1]
        sa, sb = a.advance(0.04, ids, pos), b.advance(0.04, ids, pos)
        assert (sa.action_ids == sb.action_ids).all() and sa.events == sb.events, k
    with pytest.raises(crowdfit.CrowdfitError, match="snapshot"):
        crowdfit.Fitter.restore(graph, data[:-3])


def test_the_fifteen_lines_of_the_docs_run(tmp_path, monkeypatch, capsys):
    # docs/python.md's first example, as written, in a scratch folder.
    doc = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "python.md")
    text = open(doc, encoding="utf-8").read()
    code = text.split("```python\n", 1)[1].split("```", 1)[0]
    assert "crowdfit.Fitter(graph" in code
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "docs/python.md", "exec"), {})
    out = capsys.readouterr().out.splitlines()
    assert 0.0 <= float(out[0]) < 1.0, out[:3]
    assert any(" started " in line for line in out[1:]), out[:5]


def test_a_cvat_export_reads_onto_the_ground_through_the_homography():
    fixtures = os.path.join(os.path.dirname(__file__), "..", "..", "fixtures", "pixels")
    df = crowdfit.read(
        os.path.join(fixtures, "concourse.xml"),
        fps=25.0,
        homography=os.path.join(fixtures, "H.txt"),
        actions=os.path.join(fixtures, "actions.txt"),
    )
    people = df[df.kind == "person"]
    assert people.id.nunique() == 3, "the car is skipped"
    first = people[(people.frame == 0) & (people.id == "p0")].iloc[0]
    assert abs(first.x - 2.0) < 1e-9 and abs(first.y - 3.0) < 1e-9
    assert set(people.action) >= {"phone", "talk_left", "look_left"}
    mot = crowdfit.read(
        os.path.join(fixtures, "gt.txt"), fps=25.0, homography=os.path.join(fixtures, "H.txt")
    )
    assert mot[mot.kind == "person"].id.nunique() == 3
    with pytest.raises(crowdfit.CrowdfitError, match="homography"):
        crowdfit.read(os.path.join(fixtures, "gt.txt"), fps=25.0)
    with pytest.raises(crowdfit.CrowdfitError, match="unknown pixel order"):
        crowdfit.read(
            os.path.join(fixtures, "gt.txt"),
            homography=os.path.join(fixtures, "H.txt"),
            pixel_order="xy",
        )
    with pytest.raises(crowdfit.CrowdfitError, match="unknown format `xls`; expected csv"):
        crowdfit.read(os.path.join(fixtures, "gt.txt"), format="xls")


def test_a_kpf_annotation_reads_onto_the_ground_through_its_camera_model():
    fixtures = os.path.join(os.path.dirname(__file__), "..", "..", "fixtures", "pixels")
    camera = os.path.join(fixtures, "concourse.krtd")
    df = crowdfit.read(os.path.join(fixtures, "concourse.geom.yml"), fps=10.0, camera=camera)
    people = df[df.kind == "person"]
    # The car is not a person; fragment 13 is joined back into person 3.
    assert sorted(people.id.unique()) == ["p1", "p2", "p3", "p4"]
    talk = people[(people.id == "p1") & (people.action == "person_talks_to_person")]
    assert (talk.frame.min(), talk.frame.max()) == (20, 70)
    apart = crowdfit.read(
        os.path.join(fixtures, "concourse.geom.yml"), fps=10.0, camera=camera, join=False
    )
    assert apart[apart.kind == "person"].id.nunique() == 5
    raw = crowdfit.read(
        os.path.join(fixtures, "concourse.geom.yml"), fps=10.0, camera=camera, smooth=0.0
    )
    truth = pd.read_csv(os.path.join(fixtures, "concourse.truth.csv"))
    p1 = raw[(raw.id == "p1")].set_index("frame")
    t1 = truth[truth.id == 1].set_index("frame")
    assert ((p1.x - t1.x) ** 2 + (p1.y - t1.y) ** 2).max() ** 0.5 < 0.01
    with pytest.raises(crowdfit.CrowdfitError, match="not both"):
        crowdfit.read(
            os.path.join(fixtures, "concourse.geom.yml"),
            camera=camera,
            homography=os.path.join(fixtures, "H.txt"),
        )
