# `wsplat render INPUT --poses POSES.json --output 'out_%03d.EXT'` (issue 27): every pose's file
# equals its own `wsplat render` (parallel, oblique, cone beam, per-pose level, auto level, size and
# pixel), numbered from 0; the JSON lists every pose; bad pose files and patterns exit 2.
# Usage: drr_poses.py path/to/wsplat TMPDIR
import json, os, sys

import numpy as np

import drr_common

W, T = sys.argv[1], sys.argv[2]
src = ['phantom:blobs:40', '--size', '48']
poses = [{"direction": [0, 0, 1], "up": [0, 1, 0]},
         {"direction": [0.3, -0.4, 0.866], "up": [0, 1, 0], "level": 1},
         {"direction": [1, 0, 0], "up": [0, 0, 1], "camera_distance": 120, "view_angle": 25},
         {"direction": [0.6, 0.8, 0], "up": [0, 0, 1], "size": 32, "pixel": 2.5},
         {"direction": [0, 1, 0], "up": [0, 0, 1], "level": "auto"},
         {"direction": [0.2, 0.1, 0.97], "up": [0, 1, 0], "camera_distance": 0}]
singles = [['--direction', '0,0,1', '--up', '0,1,0'],
           ['--direction', '0.3,-0.4,0.866', '--up', '0,1,0', '--level', '1'],
           ['--direction', '1,0,0', '--up', '0,0,1', '--camera-distance', '120', '--view-angle', '25'],
           ['--direction', '0.6,0.8,0', '--up', '0,0,1', '--size', '32', '--pixel', '2.5'],
           ['--direction', '0,1,0', '--up', '0,0,1', '--level', 'auto'],
           ['--direction', '0.2,0.1,0.97', '--up', '0,1,0']]
json.dump(poses, open(T + '/poses.json', 'w'))


def run(args, code=0):
    return drr_common.run([W, 'render'] + args, code)


load = drr_common.load_vti


d = json.loads(run(src + ['--poses', T + '/poses.json', '--output', T + '/pose_%03d.vti', '--json']).stdout)
assert d['pose_count'] == len(poses) and len(d['poses']) == len(poses), d.keys()
for k in ('load', 'pyramid', 'frames', 'total'):
    assert k in d['time_s'], k
for i, (pose, single) in enumerate(zip(poses, singles)):
    rep = d['poses'][i]
    assert rep['pose'] == i and rep['output'] == T + '/pose_%03d.vti' % i, rep['output']
    s = json.loads(run(src + single + ['--output', T + '/single.vti', '--json']).stdout)
    for k in ('level', 'step', 'predicted_error', 'size', 'pixel', 'splats'):
        assert rep[k] == s[k], (i, k, rep[k], s[k])
    assert rep['geometry']['projection'] == s['geometry']['projection']
    a, b = load(T + '/pose_%03d.vti' % i), load(T + '/single.vti')
    e = np.linalg.norm(a - b) / np.linalg.norm(b)
    print('pose %d (%s, level %d): relative difference to its own render %.1e' % (i, s['geometry']['projection'], s['level'], e))
    assert e <= 1e-6, e
assert not os.path.exists(T + '/pose_%03d.vti' % len(poses))
# Bad pose files and patterns: exit 2 with a message naming the problem.
json.dump([{"direction": [0, 0, 1]}], open(T + '/noup.json', 'w'))
json.dump([{"direction": [0, 0, 1], "up": [0, 1, 0], "zoom": 2}], open(T + '/key.json', 'w'))
json.dump({"direction": [0, 0, 1]}, open(T + '/obj.json', 'w'))
open(T + '/bad.json', 'w').write('[{"direction": [0, 0')
for args, word in [(['--poses', T + '/noup.json', '--output', T + '/x_%d.vti'], 'up'),
                   (['--poses', T + '/key.json', '--output', T + '/x_%d.vti'], 'zoom'),
                   (['--poses', T + '/obj.json', '--output', T + '/x_%d.vti'], 'list'),
                   (['--poses', T + '/bad.json', '--output', T + '/x_%d.vti'], 'JSON'),
                   (['--poses', T + '/poses.json', '--output', T + '/x.vti'], '%d'),
                   (['--poses', T + '/poses.json', '--output', T + '/x_%d_%d.vti'], '%d'),
                   (['--poses', T + '/poses.json', '--direction', '1,0,0', '--output', T + '/x_%d.vti'], '--direction')]:
    p = run(src + args, code=2)
    assert word in p.stderr, (args, p.stderr)
print('bad pose files refused with exit 2')
print('poses checks passed')
