#!/usr/bin/env python3
"""Mean ± sd over the fitter seeds of each row of tools/matrix-sweep.sh runs.

usage: tools/matrix-sweep-summary.py [--base BASE_DIR] OUT_DIR...   (one OUT_DIR per setting)

With --base, every figure of a setting is marked `+` (better) or `-` (worse) where it differs
from the same row of BASE_DIR by more than 2 standard errors of the difference of the means
(5 seeds each), and the fit seconds (time.txt, from the sweep) are given as a ratio to BASE's.
"""
import csv
import glob
import math
import os
import statistics as st
import sys

FIGS = [  # (column, label, lower is better)
    ("context_tv", "context TV", True),
    ("tv_distance", "TV", True),
    ("mean_length_error", "length err", True),
    ("thin_air_rate", "thin air", True),
    ("instance_ratio", "instances", None),  # closer to 1 is better
]


def load(row_dir):
    f = os.path.join(row_dir, "eval.csv")
    first = {}
    truth = None
    for r in csv.DictReader(open(f)):
        if r["file"] == "truth":
            truth = truth or r
        else:
            first.setdefault(r["file"], r)
    runs = list(first.values())
    figs = {k: [float(x[k]) for x in runs] for k, _, _ in FIGS}
    none = {}
    for c in ("beside", "poi", "alone", "other"):
        if float(truth["frames_%s" % c]) > 0:
            none[c] = (float(truth["none_%s_pct" % c]), [float(x["none_%s_pct" % c]) for x in runs])
    secs = None
    t = os.path.join(row_dir, "time.txt")
    if os.path.exists(t):
        secs = dict(line.split() for line in open(t) if line.strip())
    return figs, none, secs


def verdict(k, a, b, lower):
    se = math.sqrt(st.variance(a) / len(a) + st.variance(b) / len(b))
    ma, mb = st.mean(a), st.mean(b)
    if abs(ma - mb) <= 2 * se:
        return " "
    if lower is None:
        better = abs(ma - 1) < abs(mb - 1)
    else:
        better = (ma < mb) == lower
    return "+" if better else "-"


args = sys.argv[1:]
base = None
if args[:1] == ["--base"]:
    base, args = args[1], args[2:]
for out in args:
    print(out)
    for d in sorted(glob.glob(os.path.join(out, "*", ""))):
        d = d.rstrip("/")
        row = os.path.basename(d)
        if not os.path.exists(os.path.join(d, "eval.csv")):
            continue
        figs, none, secs = load(d)
        ref = None
        bd = base and os.path.join(base, row)
        if bd and os.path.exists(os.path.join(bd, "eval.csv")):
            ref = load(bd)
        parts = []
        for k, label, lower in FIGS:
            mark = verdict(k, figs[k], ref[0][k], lower) if ref else ""
            parts.append("%s %.3f±%.3f%s" % (label, st.mean(figs[k]), st.stdev(figs[k]), mark))
        line = "  %-34s %s" % (row, "  ".join(parts))
        if secs:
            line += "  fit %ss" % secs.get("fit", "?")
            if ref and ref[2] and "fit" in ref[2]:
                line += " (%.2fx)" % (float(secs["fit"]) / float(ref[2]["fit"]))
        print(line)
        print(
            "    none %% (truth / fit): %s"
            % ", ".join("%s %.1f / %.1f" % (c, t, st.mean(v)) for c, (t, v) in none.items())
        )
