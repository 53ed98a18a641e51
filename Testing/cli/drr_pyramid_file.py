# `wsplat pyramid INPUT --output P.vtm` and `wsplat render P.vtm` (issue 27): the pyramid written
# once renders without a rebuild, every image and JSON number equal to rendering INPUT (levels 0,
# 2 and auto, parallel and cone beam, --poses); a pyramid of another degree, --hu and a file that
# is not a pyramid are refused.
# Usage: drr_pyramid_file.py path/to/wsplat TMPDIR
import json, sys

import numpy as np

import drr_common

W, T = sys.argv[1], sys.argv[2]
src = 'phantom:blobs:40'


def run(args, code=0):
    return drr_common.run([W] + args, code)


load = drr_common.load_vti


run(['pyramid', src, '--levels', '3', '--output', T + '/p.vtm'])
for extra in (['--level', '0'], ['--level', '2', '--angles', '0.3,0.6'], ['--level', 'auto'],
              ['--camera-distance', '150', '--direction', '0.2,0.1,0.97']):
    a = json.loads(run(['render', T + '/p.vtm', '--size', '48', '--json', '--output', T + '/a.vti'] + extra).stdout)
    b = json.loads(run(['render', src, '--size', '48', '--json', '--output', T + '/b.vti'] + extra).stdout)
    diff = [k for k in a if k not in ('time_s', 'output', 'levels') and a[k] != b.get(k)]
    assert not diff, (extra, diff, [(a[k], b[k]) for k in diff])
    assert np.array_equal(load(T + '/a.vti'), load(T + '/b.vti')), extra
    assert a['time_s']['pyramid'] == 0, a['time_s']
    print('P.vtm %s: the same image and numbers as rendering the volume' % ' '.join(extra))
json.dump([{"direction": [0, 0, 1], "up": [0, 1, 0]}, {"direction": [1, 0, 0], "up": [0, 0, 1], "level": 1}],
          open(T + '/poses.json', 'w'))
run(['render', T + '/p.vtm', '--size', '32', '--poses', T + '/poses.json', '--output', T + '/q_%d.vti'])
run(['render', src, '--size', '32', '--direction', '1,0,0', '--up', '0,0,1', '--level', '1', '--output', T + '/q.vti'])
assert np.array_equal(load(T + '/q_1.vti'), load(T + '/q.vti'))
print('P.vtm with --poses: the same images')
for args, code, word in [(['render', T + '/p.vtm', '--degree', '5', '--output', T + '/x.vti'], 1, 'degree'),
                         (['render', T + '/p.vtm', '--hu', '--output', T + '/x.vti'], 2, '--hu'),
                         (['render', T + '/p.vtm', '--level', '7', '--output', T + '/x.vti'], 1, 'does not exist'),
                         (['render', T + '/missing.vtm', '--output', T + '/x.vti'], 1, 'missing.vtm')]:
    p = run(args, code)
    assert word in p.stderr, (args, p.stderr)
open(T + '/junk.vtm', 'w').write('not xml')
p = run(['render', T + '/junk.vtm', '--output', T + '/x.vti'], 1)
assert 'junk.vtm' in p.stderr, p.stderr
print('bad pyramids refused with a message')
print('pyramid file checks passed')
