#!/usr/bin/python3
"""docs/model_check.md tables from model_check.py's JSON. Usage: model_table.py OUT/model_check.json"""
import json, sys
d = json.load(open(sys.argv[1]))
print("| data | pixel (voxels) | level | h | measured | predicted | predicted / measured |")
print("|---|---|---|---|---|---|---|")
for r in d["rows"]:
    print("| %s | %d | %d | %g | %.3g | %.3g | %.2f |" % (r["data"], r["pixel"], r["level"], r["h"], r["measured"],
                                                       r["predicted"], r["predicted"] / max(r["measured"], 1e-15)))
print()
print("| data | pixel | budget | chosen (level, h) | measured | meets | frame s | fastest meeting (level, h, frame s) | ratio |")
print("|---|---|---|---|---|---|---|---|---|")
for a in d["autos"]:
    f = a["fastest_meeting"]
    ratio = a["frame_s"] / f["frame_s"] if f else float("nan")
    print("| %s | %d | %g | %d, %g | %.3g | %s | %.4f | %s | %.2f |" % (
        a["data"], a["pixel"], a["budget"], a["level"], a["h"], a["measured"], "yes" if a["measured"] <= a["budget"] else "NO",
        a["frame_s"], "%d, %g, %.4f" % (f["level"], f["h"], f["frame_s"]) if f else "none measured", ratio))
