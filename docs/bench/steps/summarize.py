#!/usr/bin/env python3
"""The figures of docs/BENCHMARKS.md, "Three more changes, measured", "Fewer reads", "Less code" and "The repeat walk
without the outside walk": each material's best of its rounds per variant, and each variant's ratio to the walk as it
was (the rounds: h200/both_reads_{a,b,c}N.csv, h200/min_read_{rg,r}N.csv, h200/sibling_{a,g,h}N.csv,
h100/literal_{a,n}N.csv, h200/repeat_{a,w,x}N.csv, h100/repeat2_{a,w,y}N.csv). Usage: summarize.py [DIR]."""
import csv, glob, os, sys

d = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))


def best(pattern):
    out, spread = {}, 0.0
    files = sorted(glob.glob(os.path.join(d, pattern)))
    for f in files:
        for r in csv.DictReader(open(f)):
            out.setdefault((r["material"], int(r["angle"])), []).append(float(r["cost"]))
    for v in out.values():
        spread = max(spread, (max(v) - min(v)) / min(v))
    return {key: min(v) for key, v in out.items()}, spread, len(files)


runs = [("both reads (b) and the cell's maximum (c) against the walk as it was (a), H200", "h200/both_reads_a[0-9].csv",
         [("b", "h200/both_reads_b[0-9].csv"), ("c", "h200/both_reads_c[0-9].csv")]),
        ("the maxima only as R32F (r) against RG32F (rg), both baked on the CPU, H200", "h200/min_read_rg[0-9].csv",
         [("r", "h200/min_read_r[0-9].csv")]),
        ("sibling blocks at tolerance 0 (g) and at every tolerance (h) against the walk as it was (a), H200",
         "h200/sibling_a[0-9].csv", [("g", "h200/sibling_g[0-9].csv"), ("h", "h200/sibling_h[0-9].csv")]),
        ("tolerance 0 compiled in (n) against the walk as it was (a), H100", "h100/literal_a[0-9].csv",
         [("n", "h100/literal_n[0-9].csv")]),
        ("under repeat: no outside walk (w), and the corners wrapped by a subtraction too (x), against the walk as it"
         " was (a), H200", "h200/repeat_a[0-9].csv", [("w", "h200/repeat_w[0-9].csv"), ("x", "h200/repeat_x[0-9].csv")]),
        ("under repeat: no outside walk (w), and the gather's test reduced to the far corner too (y, kept), against"
         " the walk as it was (a), H100", "h100/repeat2_a[0-9].csv",
         [("w", "h100/repeat2_w[0-9].csv"), ("y", "h100/repeat2_y[0-9].csv")])]
for title, base, others in runs:
    a, s, n = best(base)
    rest = [(name,) + best(pat) for name, pat in others]
    print(f"{title}: {n} rounds each; rounds of one variant agree within {100 * max([s] + [x[2] for x in rest]):.2f}%")
    base_name = base.split("/")[-1].split("_")[-1].rstrip("[0-9].csv")
    print(f"| material | angle | {base_name} | " + " | ".join(f"{x[0]} (ratio)" for x in rest) + " |")
    print("|---|---|---|" + "---|" * len(rest))
    for key in sorted(a):
        cells = " | ".join(f"{x[1][key]:.2f} ({x[1][key] / a[key]:.3f})" for x in rest)
        print(f"| {key[0]} | {key[1]} | {a[key]:.2f} | {cells} |")
    print()
