#!/usr/bin/env python3
"""Mean ± sd over the fitter seeds of each row of tools/matrix-sweep.sh runs.

usage: tools/matrix-sweep-summary.py OUT_DIR...   (one OUT_DIR per setting)
"""
import csv
import glob
import os
import statistics as st
import sys

for out in sys.argv[1:]:
    print(out)
    for f in sorted(glob.glob(os.path.join(out, "*", "eval.csv"))):
        first = {}
        for r in csv.DictReader(open(f)):
            if r["file"] != "truth":
                first.setdefault(r["file"], r)
        runs = list(first.values())
        truth = next(r for r in csv.DictReader(open(f)) if r["file"] == "truth")

        def v(k):
            return [float(x[k]) for x in runs]

        print(
            "  %-36s context TV %.3f ± %.3f  TV %.3f  length err %.3f  instances %.2f"
            % (
                os.path.basename(os.path.dirname(f)),
                st.mean(v("context_tv")),
                st.stdev(v("context_tv")),
                st.mean(v("tv_distance")),
                st.mean(v("mean_length_error")),
                st.mean(v("instance_ratio")),
            )
        )
        print(
            "    none %% (truth / fit): %s"
            % ", ".join(
                "%s %.1f / %.1f" % (c, float(truth["none_%s_pct" % c]), st.mean(v("none_%s_pct" % c)))
                for c in ("beside", "poi", "alone", "other")
                if float(truth["frames_%s" % c]) > 0
            )
        )
