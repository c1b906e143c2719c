#!/usr/bin/env python3
"""Two fidelity matrices' matrix.csv side by side, row by row: mean ± sd over the fitter
seeds of every figure the fidelity rule judges, marked (better) / (worse) where the means
differ by more than 2 standard errors of the difference (docs/results.md).

usage: tools/matrix-compare.py BEFORE/matrix.csv AFTER/matrix.csv [COLUMN[=AFTER_COLUMN] ...]

Columns default to default, paper and prior, each compared with the same column after;
`default=clocked` compares BEFORE's default with AFTER's clocked column (the same
decision, to check it is unchanged), `clocked=default` the other way round. The last line
counts the (better) and (worse) marks of each comparison.
"""
import csv
import math
import statistics as st
import sys

FIGURES = [
    ("context_tv", "context TV", "%.3f"),
    ("worst_none_gap_points", "worst none gap", "%.1f"),
    ("tv_distance", "TV", "%.3f"),
    ("mean_length_error", "mean length err", "%.3f"),
    ("longest_length_error", "longest action's length err", "%.3f"),
    ("thin_air_rate", "thin-air", "%.3f"),
    ("instance_ratio", "instances fitted/true", "%.2f"),
]


def load(p):
    d = {}
    for r in csv.DictReader(open(p)):
        d.setdefault((r["row"], r["column"]), []).append(r)
    return d


def ms(rs, k):
    v = [float(r[k]) for r in rs]
    return st.mean(v), (st.stdev(v) if len(v) > 1 else 0.0)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    a, b = load(sys.argv[1]), load(sys.argv[2])
    pairs = [tuple((c + "=" + c).split("=")[:2]) for c in sys.argv[3:]] or [
        ("default", "default"),
        ("paper", "paper"),
        ("prior", "prior"),
    ]
    head = " | ".join(f"{name} before | after" for _, name, _ in FIGURES)
    print(f"| row | column | {head} |")
    print("|---|---|" + "---:|---:|" * len(FIGURES))
    tally = {}
    rows = []
    for row, _ in a:
        if row not in rows:
            rows.append(row)
    for row in rows:
        for ca, cb in pairs:
            if (row, ca) not in a or (row, cb) not in b:
                continue
            ra, rb = a[(row, ca)], b[(row, cb)]
            cells = []
            for k, _, f in FIGURES:
                m0, s0 = ms(ra, k)
                m1, s1 = ms(rb, k)
                se = math.sqrt(s0**2 / len(ra) + s1**2 / len(rb))
                if k == "instance_ratio":
                    better = abs(m1 - 1) < abs(m0 - 1)
                else:
                    better = m1 < m0
                mark = ""
                if abs(m1 - m0) > 2 * se:
                    mark = " (better)" if better else " (worse)"
                    t = tally.setdefault(f"{ca}→{cb}", [0, 0])
                    t[0 if better else 1] += 1
                cells.append((f % m0) + " ± " + (f % s0))
                cells.append((f % m1) + " ± " + (f % s1) + mark)
            label = ca if ca == cb else f"{ca} → {cb}"
            print(f"| {row} | {label} | {' | '.join(cells)} |")
    for k, (better, worse) in tally.items():
        print(f"\n{k}: {better} figures better, {worse} worse beyond 2 SE")


main()
