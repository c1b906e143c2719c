#!/usr/bin/env python3
"""Two fidelity matrices' matrix.csv side by side, row by row, for the default, paper and
prior columns: mean ± sd over the fitter seeds, marked (better) / (worse) where the means
differ by more than 2 standard errors of the difference.

usage: tools/matrix-compare.py BEFORE/matrix.csv AFTER/matrix.csv
"""
import csv, statistics as st, math, sys
def load(p):
    d={}
    for r in csv.DictReader(open(p)):
        d.setdefault((r['row'],r['column']),[]).append(r)
    return d
a=load(sys.argv[1]); b=load(sys.argv[2])
def ms(rs,k):
    v=[float(r[k]) for r in rs]; return st.mean(v), st.stdev(v)
print("| row | column | context TV before | after | worst none gap before | after | TV before | after | length err before | after |")
print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
for (row,col) in a:
    if col not in ('default','prior','paper'): continue
    if (row,col) not in b: continue
    cells=[]
    for k in ('context_tv','worst_none_gap_points','tv_distance','mean_length_error'):
        m0,s0=ms(a[(row,col)],k); m1,s1=ms(b[(row,col)],k)
        se=math.sqrt(s0**2/len(a[(row,col)])+s1**2/len(b[(row,col)]))
        mark='' if abs(m1-m0)<=2*se else (' (better)' if m1<m0 else ' (worse)')
        f='%.1f' if 'gap' in k else '%.3f'
        cells.append((f%m0)+' ± '+(f%s0)); cells.append((f%m1)+' ± '+(f%s1)+mark)
    print('| %s | %s | %s |'%(row,col,' | '.join(cells)))
