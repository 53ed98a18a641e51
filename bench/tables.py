#!/usr/bin/python3
"""Markdown tables for docs/benchmark.md from `wsplat bench` CSV files.

Usage: bench/tables.py bench.csv [more.csv ...]

Prints (1) per scene: frame / error of Method 2 at levels 0-2, Method 1 level 0 and every peer
found; (2) RTK and plastimatch against our coarsest level whose error is at most theirs; (3) the
frame-time exponent of Method 2 in M per level (at the first screen size that has several M).
"""
import csv
import math
import sys

rows = []
for path in sys.argv[1:]:
    rows += list(csv.DictReader(open(path)))


def find(ph, m, n, method, level=None):
    for r in rows:
        if (r["phantom"] == ph and int(r["volume_size"]) == m and int(r["screen_size"]) == n
                and method in r["method"] and (level is None or r["level"] == str(level))):
            return float(r["frame_s"]), float(r["rel_l2_error"])
    return None


def cell(x):
    return "%.4f / %.1e" % x if x else "-"


scenes = sorted({(r["phantom"], int(r["volume_size"]), int(r["screen_size"])) for r in rows})
peers = [("reslice linear", "linear"), ("reslice cubic", "cubic"), ("reslice B-spline", "B-spline"),
         ("GPU ADDITIVE", "GPU"), ("RTK Joseph", "RTK"), ("plastimatch exact", "plastimatch")]
print("| scene | Method 2, level 0 | level 1 | level 2 | Method 1, level 0 | " +
      " | ".join(p[0] for p in peers) + " |")
print("|---" * (5 + len(peers)) + "|")
for ph, m, n in scenes:
    m2 = [find(ph, m, n, "Method 2", j) for j in range(3)]
    print("| %s %d^3 -> %d^2 | %s | %s | %s | %s | %s |" % (ph, m, n, cell(m2[0]), cell(m2[1]), cell(m2[2]),
          cell(find(ph, m, n, "Method 1", 0)), " | ".join(cell(find(ph, m, n, p[1])) for p in peers)))

print()
print("| scene | peer | peer frame, error | ours at <= its error | speed-up |")
print("|---|---|---|---|---|")
for ph, m, n in scenes:
    for name, key in peers:
        peer = find(ph, m, n, key)
        if not peer:
            continue
        ours = [(j, find(ph, m, n, "Method 2", j)) for j in (2, 1, 0)]
        best = next(((j, x) for j, x in ours if x and x[1] <= peer[1]), None)
        if best:
            print("| %s %d^3 -> %d^2 | %s | %.4f s, %.1e | level %d: %.4f s, %.1e | %.1fx |" % (
                ph, m, n, name, peer[0], peer[1], best[0], best[1][0], best[1][1], peer[0] / best[1][0]))
        else:
            print("| %s %d^3 -> %d^2 | %s | %.4f s, %.1e | none (below our floor) | - |" % (
                ph, m, n, name, peer[0], peer[1]))

print()
for n in sorted({s[2] for s in scenes}):
    ms = sorted({s[1] for s in scenes if s[0] == "blobs" and s[2] == n})
    if len(ms) < 2:
        continue
    for j in range(3):
        t = [find("blobs", m, n, "Method 2", j) for m in ms]
        ex = ["%.2f" % math.log2(t[i + 1][0] / t[i][0]) for i in range(len(ms) - 1) if t[i] and t[i + 1]]
        print("N = %d, level %d: frames %s s for M = %s; exponents %s" % (
            n, j, ", ".join("%.4f" % x[0] for x in t if x), ", ".join(map(str, ms)), ", ".join(ex)))
