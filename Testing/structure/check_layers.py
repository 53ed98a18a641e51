#!/usr/bin/env python3
"""Structure.layers: the kernels' stages include only their own headers and those of the stages
before them (Filters/Spline < Rendering/Splat < Rendering/Budget < Rendering/Engine <
Rendering/Verification), and no kernel includes a VTK header.
Usage: check_layers.py SOURCE_DIR"""
import os
import re
import sys

STAGES = ["Filters/Spline", "Rendering/Splat", "Rendering/Budget", "Rendering/Engine", "Rendering/Verification"]
root = sys.argv[1]
stage_of = {}
for rank, stage in enumerate(STAGES):
    for name in os.listdir(os.path.join(root, stage)):
        stage_of[name] = rank
include = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')
faults = []
for rank, stage in enumerate(STAGES):
    for name in sorted(os.listdir(os.path.join(root, stage))):
        if not name.endswith((".h", ".cxx")):
            continue
        for number, line in enumerate(open(os.path.join(root, stage, name)), 1):
            m = include.match(line)
            if not m:
                continue
            header = os.path.basename(m.group(1))
            where = "%s/%s:%d" % (stage, name, number)
            if header.startswith("vtk") or "vtk" in m.group(1).split("/")[0]:
                faults.append("%s includes the VTK header %s" % (where, m.group(1)))
            elif header in stage_of and stage_of[header] > rank:
                faults.append("%s includes %s of the later stage %s" % (where, header, STAGES[stage_of[header]]))
for f in faults:
    print(f)
print("%d stages, %d files, %d faults" % (len(STAGES), len(stage_of), len(faults)))
print("1 passed" if not faults else "1 failed")
sys.exit(1 if faults else 0)
