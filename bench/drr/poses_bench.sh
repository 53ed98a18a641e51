#!/bin/bash
# 100 poses of one volume in one `wsplat render --poses` call (issue 27): the wall time against
# pyramid + frames, and poses 0, 37 and 99 against their own single renders.
#   bench/drr/poses_bench.sh build/bin/wsplat [INPUT]   (default: the MNI template of Testing/Data)
set -euo pipefail
WSPLAT=$(realpath "$1")
INPUT=$(realpath "${2:-$(dirname "$0")/../../Testing/Data/mni152_t1_1mm.nii.gz}")
TMP=$(mktemp -d); trap 'rm -rf "$TMP"' EXIT
cd "$TMP"
/usr/bin/python3 -c "
import json, math
P = []
for i in range(100):
    a = 2 * math.pi * i / 100; b = 0.3 * math.sin(3 * a)
    P.append({'direction': [math.cos(a) * math.cos(b), math.sin(a) * math.cos(b), math.sin(b)], 'up': [0, 0, 1]})
json.dump(P, open('poses.json', 'w'))"
"$WSPLAT" render "$INPUT" --poses poses.json --output 'pose_%03d.mha' --json > poses.out.json
/usr/bin/python3 - "$WSPLAT" "$INPUT" <<'PYEOF'
import json, subprocess, sys
import numpy as np, vtk
from vtk.util import numpy_support as ns
W, INPUT = sys.argv[1:3]
d = json.load(open('poses.out.json')); t = d['time_s']
print('poses %d: load %.2f s, pyramid %.2f s, frames %.2f s, total %.2f s: %.1f %% over pyramid + frames'
      % (d['pose_count'], t['load'], t['pyramid'], t['frames'], t['total'],
         100 * (t['total'] - t['load'] - t['pyramid'] - t['frames']) / (t['pyramid'] + t['frames'])))
def read(f):
    r = vtk.vtkMetaImageReader(); r.SetFileName(f); r.Update()
    return ns.vtk_to_numpy(r.GetOutput().GetPointData().GetScalars()).astype(float)
poses = json.load(open('poses.json'))
for i in (0, 37, 99):
    p = poses[i]
    subprocess.run([W, 'render', INPUT, '--direction', '%r,%r,%r' % tuple(p['direction']), '--up', '%r,%r,%r' % tuple(p['up']),
                    '--output', 'single.mha'], check=True, capture_output=True)
    a, b = read('pose_%03d.mha' % i), read('single.mha')
    print('pose %d against its own render: relative L2 %.1e' % (i, np.linalg.norm(a - b) / np.linalg.norm(b)))
PYEOF
