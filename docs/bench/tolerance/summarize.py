#!/usr/bin/env python3
"""The tables of docs/BENCHMARKS.md, "The tolerance on the bench's frames": summarize.py DIR fore|plain."""
import csv, sys, os, glob
root, mode = sys.argv[1], sys.argv[2]
def load(m):
    # As run28.sh writes them (time_MODE_MAP/time.csv), or as kept in docs/bench/tolerance/*/ (MODE_MAP.csv).
    f = next((c for c in [os.path.join(root, f'time_{mode}_{m}', 'time.csv'), os.path.join(root, f'{mode}_{m}', 'time.csv'),
                          os.path.join(root, f'{mode}_{m}.csv')] if os.path.exists(c)), None)
    if not f: return None
    d = {}
    for r in csv.DictReader(open(f)):
        k = r['material'].split('_')[-1]
        d[(k, float(r['angle']))] = float(r['cost'])
    return d
print(f"| map | 0.5 px / pom-32 at 60° | 0.5 px / pom-64 at 80–89° (mean over the angles timed) | 0.5 px × floor at 89° | exact (0 px) × floor at 60° / 89° | 0.5 px / exact at 60° / 89° |")
print("|---|---|---|---|---|---|")
for m in ['spikes','steps','noise','smooth','npot','texels','walls']:
    d = load(m)
    if not d: print(f"| {m} | (not run) |||||"); continue
    angs = sorted({a for (_, a) in d})
    band = [a for a in angs if a >= 80]
    r60 = d[('pyr05',60)]/d[('pom32',60)]
    rb = sum(d[('pyr05',a)]/d[('pom64',a)] for a in band)/len(band)
    print(f"| {m} | {r60:.2f} | {rb:.2f} | {d[('pyr05',89)]:.1f} | {d[('pyr0',60)]:.2f} / {d[('pyr0',89)]:.1f} | {d[('pyr05',60)]/d[('pyr0',60)]:.2f} / {d[('pyr05',89)]/d[('pyr0',89)]:.2f} |")
a, b = load('size256'), load('size4096')
if a and b:
    print()
    print("| angle | 0.5 px: 256² / 4096² × floor | 4096² / 256² | exact: 4096² / 256² | pom-32: 4096² / 256² |")
    print("|---|---|---|---|---|")
    for ang in sorted({x for (_, x) in a}):
        print(f"| {ang:g}° | {a[('pyr05',ang)]:.2f} / {b[('pyr05',ang)]:.2f} | {b[('pyr05',ang)]/a[('pyr05',ang)]:.2f} | {b[('pyr0',ang)]/a[('pyr0',ang)]:.2f} | {b[('pom32',ang)]/a[('pom32',ang)]:.2f} |")
