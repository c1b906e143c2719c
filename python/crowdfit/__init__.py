"""crowdfit for Python: fit behaviours (talk, look around, phone...) to pedestrian trajectories.

Tables are pandas DataFrames with the columns of crowdfit's annotated CSV format
(``docs/formats.md``): ``frame`` (int), ``id`` (str), ``kind`` ("person" or "poi"), ``x``,
``y`` (metres), ``action`` ("none" for no action) and, for fitted tables, ``target`` (the id
of whom or what the action is directed at, "" for nothing). The live :class:`Fitter` takes
numpy arrays. Every error of crowdfit raises :class:`CrowdfitError` (a ``ValueError``) with
crowdfit's own message; a missing file raises ``FileNotFoundError``.

See ``docs/python.md``.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import tempfile
import threading
from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np
import pandas as pd

from . import _crowdfit
from ._crowdfit import CrowdfitError, Graph

__all__ = [
    "CrowdfitError",
    "Fitter",
    "Graph",
    "Step",
    "evaluate",
    "fit",
    "from_pedpy",
    "plaza",
    "preprocess",
    "read",
    "storefront",
    "to_pedpy",
    "write",
]

PathLike = Union[str, "os.PathLike[str]"]
Table = Union[PathLike, pd.DataFrame]

_REQUIRED = ("frame", "id", "x", "y")


def _bad_row(col: pd.Series, bad: np.ndarray) -> str:
    """Where the first bad value of a column is: its row and index label, and the value."""
    k = int(np.flatnonzero(bad)[0])
    label = col.index[k]
    shown = repr(label) if isinstance(label, str) else str(label)
    return f"row {k} (index {shown}) is {col.iloc[k]}"


def _frames(col: pd.Series) -> pd.Series:
    """The frame column as int64: whole-number floats (common after a merge) are taken,
    anything else is refused by row and value."""
    if pd.api.types.is_bool_dtype(col) or not pd.api.types.is_numeric_dtype(col):
        raise CrowdfitError(f"column frame must hold whole numbers, found dtype {col.dtype}")
    if pd.api.types.is_integer_dtype(col):
        return col.astype(np.int64)
    v = col.to_numpy(dtype=np.float64, na_value=np.nan)
    bad = ~np.isfinite(v) | (v != np.floor(v)) | (np.abs(v) > 2.0**53)
    if bad.any():
        raise CrowdfitError(f"column frame must hold whole numbers: {_bad_row(col, bad)}")
    return pd.Series(v.astype(np.int64), index=col.index)


def _coords(col: pd.Series, name: str) -> pd.Series:
    """A coordinate column as float64, refused by row and value where it is not a finite
    number."""
    if pd.api.types.is_bool_dtype(col) or not pd.api.types.is_numeric_dtype(col):
        raise CrowdfitError(f"column {name} must be numeric, found dtype {col.dtype}")
    v = col.to_numpy(dtype=np.float64, na_value=np.nan)
    bad = ~np.isfinite(v)
    if bad.any():
        raise CrowdfitError(f"column {name} must hold finite numbers: {_bad_row(col, bad)}")
    return pd.Series(v, index=col.index)


def _ids(x: Any, what: str = "ids") -> np.ndarray:
    """Agent or POI ids as int64: integers, or whole-number floats; a fraction, NaN, or a
    number beyond int64 is refused, naming its place and value (they were truncated)."""
    a = np.asarray(x)
    if a.dtype.kind in "iu":
        if a.dtype.kind == "u" and a.size and a.max() > np.iinfo(np.int64).max:
            k = int(np.argmax(a.ravel()))
            raise CrowdfitError(f"{what}[{k}] is {a.ravel()[k]}, beyond the largest id 2^63 - 1")
        return np.ascontiguousarray(a, dtype=np.int64)
    if a.dtype.kind == "f":
        flat = a.ravel()
        with np.errstate(invalid="ignore"):
            bad = ~np.isfinite(flat) | (flat != np.floor(flat)) | (np.abs(flat) >= 2.0**63)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise CrowdfitError(f"{what} must be whole numbers: {what}[{k}] is {flat[k]}")
        return np.ascontiguousarray(a, dtype=np.int64)
    raise CrowdfitError(f"{what} must be integers, got an array of {a.dtype}")


def _one_id(x: Any) -> int:
    """One agent id, checked as :func:`_ids` checks an array of them."""
    return int(_ids(np.asarray([x]), "agent")[0])


def _to_text(df: pd.DataFrame) -> str:
    """A DataFrame as annotated CSV text."""
    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"expected a pandas DataFrame, got {type(df).__name__}")
    missing = [c for c in _REQUIRED if c not in df.columns]
    if missing:
        raise CrowdfitError(
            f"the DataFrame lacks the column(s) {', '.join(missing)}; "
            "crowdfit needs frame, id, x, y (and optionally kind, action, target, group)"
        )
    out = pd.DataFrame(
        {
            "frame": _frames(df["frame"]),
            "id": df["id"].astype(str),
            "kind": df["kind"].astype(str) if "kind" in df.columns else "person",
            "x": _coords(df["x"], "x"),
            "y": _coords(df["y"], "y"),
            "action": (
                df["action"].fillna("none").astype(str).replace("none", "")
                if "action" in df.columns
                else ""
            ),
        }
    )
    if "target" in df.columns:
        out["target"] = df["target"].fillna("").astype(str)
    if "group" in df.columns:
        out["group"] = df["group"].fillna("").astype(str)
    return out.to_csv(index=False)


def _from_text(text: str) -> pd.DataFrame:
    """Annotated CSV text as a DataFrame (action "none" for no action)."""
    df = pd.read_csv(
        io.StringIO(text),
        dtype={"id": str, "kind": str, "action": str, "target": str, "group": str},
        keep_default_na=False,
    )
    df["action"] = df["action"].replace("", "none")
    return df


def read(
    path: PathLike,
    format: Optional[str] = None,
    fps: float = 25.0,
    homography: Optional[PathLike] = None,
    pixel_order: str = "row-col",
    actions: Optional[PathLike] = None,
    camera: Optional[PathLike] = None,
    smooth: float = 0.4,
    join: bool = True,
) -> pd.DataFrame:
    """Reads any file crowdfit reads as a DataFrame.

    ``format`` is one of csv, vsp, eth, scene, sqlite (JuPedSim), ndjson (TrajNet++),
    vadere, cvat (CVAT video XML), mot (MOTChallenge) or kpf (DIVA KPF); guessed from the
    name or content when None. ``fps`` is the frame rate of a CSV file, the rate vsp and
    obsmat files are resampled to, or the video's rate for the pixel formats. Those need
    ``homography``, the image-to-ground homography file (``H.txt``, ETH/UCY convention;
    ``pixel_order`` "col-row" for OpenCV's), or ``camera``, a KRTD camera model; they take
    an optional action map ``actions``, smooth each track over ``smooth`` seconds (0: not
    at all) and ``join`` the fragments a tool split a person into (docs/own-video.md).
    """
    text = _crowdfit.read_text(
        os.fspath(path),
        format,
        fps,
        None if homography is None else os.fspath(homography),
        pixel_order,
        None if actions is None else os.fspath(actions),
        None if camera is None else os.fspath(camera),
        float(smooth),
        bool(join),
    )
    return _from_text(text)


def storefront(seconds: float = 60.0, seed: int = 1) -> pd.DataFrame:
    """crowdfit's built-in store-front scene (a 24 m x 4 m sidewalk with shop windows,
    people walking alone and in groups, tagged by its behaviour model): the demo's
    training data, as a DataFrame. The same seed gives the same scene."""
    return _from_text(_crowdfit.storefront_text(float(seconds), int(seed)))


def plaza(seconds: float = 60.0, seed: int = 1) -> pd.DataFrame:
    """The plaza scene (a 30 m x 5 m square with stalls, its own behaviour conventions:
    people slow down to look back or down), tagged, as a DataFrame."""
    return _from_text(_crowdfit.plaza_text(float(seconds), int(seed)))


def write(df: pd.DataFrame, path: PathLike, fps: float = 25.0) -> None:
    """Writes a DataFrame in the format ``path``'s name says: ``.csv``, ``.ndjson``
    (TrajNet++) or ``.sqlite``/``.db`` (JuPedSim, actions in the ``crowdfit_actions``
    table). The file is replaced atomically."""
    _crowdfit.write_text(_to_text(df), os.fspath(path), fps)


def _as_paths(inputs: Sequence[Table], scratch: str) -> List[str]:
    paths = []
    for i, x in enumerate(inputs):
        if isinstance(x, pd.DataFrame):
            p = os.path.join(scratch, f"input{i:02d}.csv")
            with open(p, "w", encoding="utf-8") as f:
                f.write(_to_text(x))
            paths.append(p)
        else:
            paths.append(os.fspath(x))
    return paths


def preprocess(
    inputs: Union[Table, Sequence[Table]], out: PathLike, tune: bool = False, force: bool = False
) -> Graph:
    """Builds an action graph from annotated trajectories (paths or DataFrames) into the
    folder ``out``, each stage cached there as ``crowdfit preprocess`` does; with
    ``tune=True`` the parameters are first tuned by cross-validation. Returns the graph."""
    if isinstance(inputs, (str, os.PathLike, pd.DataFrame)):
        inputs = [inputs]
    out = os.fspath(out)
    os.makedirs(out, exist_ok=True)
    # DataFrames are written inside `out` so the stages' caches see the same paths again.
    scratch = os.path.join(out, "inputs")
    if any(isinstance(x, pd.DataFrame) for x in inputs):
        os.makedirs(scratch, exist_ok=True)
    graph = _crowdfit.preprocess(_as_paths(list(inputs), scratch), out, tune, force)
    return Graph.load(graph)


def fit(
    graph: Graph,
    df: pd.DataFrame,
    seed: int = 1,
    method: str = "graph",
    fps: Optional[float] = None,
) -> pd.DataFrame:
    """Tags every person of ``df`` with actions from ``graph``: returns ``df``'s rows with
    ``action`` and ``target`` replaced by the fitted ones (other columns kept).

    ``method`` is graph, random, random-vm or prior (the baselines); ``fps`` is the
    table's frame rate (default: the graph's). The same seed gives the same tags."""
    if not isinstance(graph, Graph):
        raise TypeError(f"expected a crowdfit.Graph, got {type(graph).__name__}")
    fitted = _from_text(_crowdfit.fit_text(graph, _to_text(df), seed, method, fps))
    extra = [
        c for c in df.columns if c not in ("frame", "id", "kind", "x", "y", "action", "target")
    ]
    if not extra:
        return fitted
    # Carry the input's other columns over, row by row.
    left = df[["frame", "id", *extra]].assign(id=df["id"].astype(str))
    return fitted.merge(left, on=["frame", "id"], how="left")


def evaluate(truth: Table, fitted: Table, fps: float = 25.0) -> Dict[str, Any]:
    """The ``crowdfit eval`` figures of ``fitted`` against ``truth`` (DataFrames or
    paths): ``tv_distance``, ``mean_length_error``, ``thin_air_rate``, ``instance_ratio``,
    ``context_tv``; ``contexts`` (per stimulus context its frames, the none share of the
    truth and of the fit, and the TV of the action shares); ``length_errors`` per action;
    and ``truth`` / ``fitted``, each table's per-action share, mean length and instances."""

    def text(x: Table) -> str:
        if isinstance(x, pd.DataFrame):
            return _to_text(x)
        return _crowdfit.read_text(os.fspath(x), None, fps)

    raw = json.loads(_crowdfit.evaluate_json(text(truth), text(fitted), fps))
    s = raw["against_truth"][0]["summary"]
    return {
        "tv_distance": s["tv_distance"],
        "mean_length_error": s["mean_length_error"],
        "thin_air_rate": s["thin_air_rate"],
        "instance_ratio": s["instance_ratio"],
        "context_tv": s["context"]["tv"],
        "contexts": s["context"]["rows"],
        "length_errors": {a: e for a, e in s["length_errors"]},
        "truth": raw["files"][0],
        "fitted": raw["files"][1],
    }


class Step:
    """The tags of one :meth:`Fitter.advance`, aligned with the ids passed."""

    __slots__ = ("_raw", "_names")

    def __init__(self, raw: Any, names: np.ndarray) -> None:
        self._raw = raw
        self._names = names

    @property
    def action_ids(self) -> np.ndarray:
        """Per agent, the index of its action in ``graph.actions`` (0: none), uint16."""
        return self._raw.action_ids

    @property
    def actions(self) -> np.ndarray:
        """Per agent, its action's name ("none" for no action)."""
        return self._names[self._raw.action_ids]

    @property
    def targets(self) -> np.ndarray:
        """Per agent, the id of whom or what its action is directed at (0 where
        ``target_kinds`` is 0: nothing)."""
        return self._raw.targets

    @property
    def target_kinds(self) -> np.ndarray:
        """Per agent: 0 no target, 1 an agent, 2 a POI."""
        return self._raw.target_kinds

    @property
    def events(self) -> List[Tuple[int, str, Optional[int], str]]:
        """(agent, action, target or None, "started" | "ended" | "answered") in the order
        they happened; "answered": the action just started is directed at an agent whose
        action is directed back, both ends of a conversation linked."""
        return self._raw.events

    @property
    def frames(self) -> int:
        """Graph frames the call ran (0 when the host ticks faster than the graph)."""
        return self._raw.frames


class Fitter:
    """The live fitter: feed agents' positions every frame, read their action tags.

    Deterministic: the same graph, seed and calls give the same tags. The settings are the
    runtime's ``FitterParams`` and C's ``CfParams``, under the same names
    (docs/runtime.md, "One face"): ``seed``; ``method`` ("graph", or a baseline "random",
    "random-vm", "prior"); ``none_weight`` (W_none, higher: fewer actions);
    ``decide_every`` (graph frames between decisions on a clock, 0: the graph's horizon);
    ``refresh_s`` (on events, the default timing, the most seconds between two
    evaluations of an agent); ``max_catch_up_s`` (the most seconds of graph frames one
    call runs after a long gap); ``kernel_query`` (None: the default for the timing, or
    "exact" / "table"); ``infer_companions`` (companions inferred from motion for agents
    in no group); ``explain`` (record every decision, for :meth:`explain`).
    """

    def __init__(
        self,
        graph: Graph,
        seed: int = 1,
        method: str = "graph",
        none_weight: float = 1.0,
        decide_every: int = 0,
        refresh_s: float = 2.0,
        max_catch_up_s: float = 2.0,
        kernel_query: Optional[str] = None,
        infer_companions: bool = True,
        explain: bool = False,
    ) -> None:
        if not isinstance(graph, Graph):
            raise TypeError(f"expected a crowdfit.Graph, got {type(graph).__name__}")
        inner = _crowdfit.Fitter(
            graph,
            seed,
            method,
            float(none_weight),
            int(decide_every),
            float(refresh_s),
            float(max_catch_up_s),
            kernel_query,
            bool(infer_companions),
            bool(explain),
        )
        self._adopt(graph, inner)

    def _adopt(self, graph: Graph, inner: Any) -> None:
        self.graph = graph
        self._inner = inner
        self._names = np.asarray(graph.actions, dtype=object)
        self._lock = threading.Lock()

    @contextlib.contextmanager
    def _owned(self) -> Iterator[Any]:
        """The inner fitter, for one call at a time: a Fitter belongs to one thread (as in
        Rust and C). A call while another thread is inside one is refused with that said,
        not left to fail as "Already borrowed"."""
        if not self._lock.acquire(blocking=False):
            raise CrowdfitError(
                "this Fitter is in use by another thread: a Fitter belongs to one thread at "
                "a time (give each thread its own, or hold a lock around its calls)"
            )
        try:
            yield self._inner
        finally:
            self._lock.release()

    def snapshot(self) -> bytes:
        """The fitter's whole state as bytes (docs/runtime.md, "Save and restore"):
        :meth:`Fitter.restore` over the same graph continues exactly where this one stands,
        with the same tags and events as if it had never stopped."""
        with self._owned() as f:
            return bytes(f.snapshot())

    @classmethod
    def restore(cls, graph: Graph, data: bytes) -> "Fitter":
        """A fitter restored from :meth:`snapshot`'s bytes over ``graph``, the graph it was
        taken against (else :class:`CrowdfitError`)."""
        if not isinstance(graph, Graph):
            raise TypeError(f"expected a crowdfit.Graph, got {type(graph).__name__}")
        self = cls.__new__(cls)
        self._adopt(graph, _crowdfit.Fitter.restore(graph, bytes(data)))
        return self

    def advance(
        self,
        dt: float,
        ids: Any,
        positions: Any,
        headings: Any = None,
        pois: Optional[Tuple[Any, Any]] = None,
    ) -> Step:
        """Advances the clock by ``dt`` seconds with the agents present now.

        ``ids``: integer array of shape (N,); ``positions``: float array (N, 2) in metres;
        ``headings``: optional (N, 2); ``pois``: optional ``(ids (M,), positions (M, 2))``.
        An agent missing from ``ids`` has left. Arrays already int64 / float64 and
        C-contiguous are read without a copy."""
        ids = _ids(ids)
        positions = np.ascontiguousarray(positions, dtype=np.float64)
        if ids.ndim != 1:
            raise CrowdfitError(f"ids must have shape (N,), got {ids.shape}")
        if positions.ndim != 2:
            raise CrowdfitError(f"positions must have shape (N, 2), got {positions.shape}")
        if headings is not None:
            headings = np.ascontiguousarray(headings, dtype=np.float64)
            if headings.ndim != 2:
                raise CrowdfitError(f"headings must have shape (N, 2), got {headings.shape}")
        if pois is not None:
            pids, ppos = pois
            pids = _ids(pids, "POI ids")
            ppos = np.ascontiguousarray(ppos, dtype=np.float64)
            if pids.ndim != 1 or ppos.shape != (len(pids), 2):
                raise CrowdfitError(
                    f"POI positions must have shape ({len(pids)}, 2) for {len(pids)} ids, "
                    f"got {ppos.shape}"
                )
            pois = (pids, ppos)
        with self._owned() as f:
            return Step(f.advance(float(dt), ids, positions, headings, pois), self._names)

    def explain(self, agent: int) -> Optional[Dict[str, Any]]:
        """The agent's last decision explained (each candidate's score, probability and
        validity, the training examples behind it), or None (made without
        ``explain=True``, or the agent has not decided)."""
        with self._owned() as f:
            j = f.explain_json(_one_id(agent))
        return None if j is None else json.loads(j)

    def speed_factors(self, ids: Any) -> np.ndarray:
        """Every agent's factor on its preferred speed now, at once (the one "speed
        factor"): its action's ``graph.walking(action)``, where an instance of an action
        that stops people stands (0) with the ``stop_chance`` it adds over idling and
        otherwise walks at ``walk_factor`` (1 while idling or for an agent not present)."""
        ids = _ids(ids)
        with self._owned() as f:
            return f.speed_factors(ids)

    def set_weight(
        self, action: Union[str, int], weight: float, agent: Optional[int] = None
    ) -> None:
        """Scales ``action``'s score (a name, or an id: its index in ``graph.actions``)
        for every agent, or for ``agent`` alone. Validity holds whatever the weights."""
        with self._owned() as f:
            f.set_weight(action, float(weight), None if agent is None else _one_id(agent))

    def set_detail(self, ids: Any, level: str, every_s: float = 1.0) -> None:
        """The host's level of detail for these agents (an id or an array of ids):
        ``"full"`` (stimuli looked at every graph frame), ``"reduced"`` (every
        ``every_s`` seconds) or ``"off"`` (nothing looked at or recorded: its actions go
        on blind, at their learned lengths and start rates, until it comes back). Agents
        not seen yet get it at their first step (docs/runtime.md, "Levels of detail")."""
        ids = np.atleast_1d(_ids(ids))
        if ids.ndim != 1:
            raise CrowdfitError(f"ids must have shape (N,), got {ids.shape}")
        with self._owned() as f:
            f.set_detail(ids, str(level), float(every_s))

    def set_group(self, ids: Any, group: Optional[int]) -> None:
        """Puts these agents (an id or an array of ids) in one group, a number of the
        host's choosing (``None``: in none). Members of a group are each other's
        companions: where the graph's training knew groups, agents talk with companions
        as its people did. Agents in no group get companions inferred from how they walk
        (docs/runtime.md, "Groups and companions")."""
        ids = np.atleast_1d(_ids(ids))
        if ids.ndim != 1:
            raise CrowdfitError(f"ids must have shape (N,), got {ids.shape}")
        with self._owned() as f:
            f.set_group(ids, None if group is None else int(group))

    @property
    def time(self) -> Optional[float]:
        """The host time of the last call, in seconds (None before the first)."""
        with self._owned() as f:
            return f.time


def to_pedpy(df: pd.DataFrame, fps: float = 25.0) -> Any:
    """The people of ``df`` as a ``pedpy.TrajectoryData`` (pedpy is an optional import);
    the actions stay in ``df``."""
    import pedpy  # optional dependency

    people = df[df["kind"] != "poi"] if "kind" in df.columns else df
    ids = people["id"].astype(str)
    codes = {k: i for i, k in enumerate(sorted(set(ids)))}
    data = pd.DataFrame(
        {
            "id": ids.map(codes).astype(int),
            "frame": people["frame"].astype(int),
            "x": people["x"].astype(float),
            "y": people["y"].astype(float),
        }
    )
    return pedpy.TrajectoryData(data=data, frame_rate=fps)


def from_pedpy(traj: Any) -> pd.DataFrame:
    """A ``pedpy.TrajectoryData`` as a crowdfit DataFrame (every row a person, action
    "none"); its frame rate is ``traj.frame_rate``."""
    d = traj.data
    return pd.DataFrame(
        {
            "frame": d["frame"].astype(int),
            "id": d["id"].astype(str),
            "kind": "person",
            "x": d["x"].astype(float),
            "y": d["y"].astype(float),
            "action": "none",
        }
    )
