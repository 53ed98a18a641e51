"""CLI.demo (issue 44): `wsplat demo` wrote levels.png (a PNG wider than tall, the two cameras'
rows of panels and the curve), level_<j>.png and a table whose errors grow with the level for
each camera; the table says where to go next.

Usage: demo_check.py DIR [closed-form]   (DIR: the demo's --output; closed-form: the phantom's run)
"""
import csv
import os
import struct
import sys

d = sys.argv[1]
closed = len(sys.argv) > 2 and sys.argv[2] == 'closed-form'
failures = []


def check(ok, what):
    print(('ok   ' if ok else 'FAIL ') + what)
    if not ok:
        failures.append(what)


with open(os.path.join(d, 'levels.png'), 'rb') as f:
    head = f.read(24)
check(head[:8] == b'\x89PNG\r\n\x1a\n', 'levels.png is a PNG')
w, h = struct.unpack('>II', head[16:24])
check(w > h > 200, 'levels.png is %d x %d (panels side by side and the curve)' % (w, h))
rows = list(csv.DictReader(open(os.path.join(d, 'table.csv'))))
for camera in ('parallel', 'cone beam'):
    lsq = sorted((int(r['level']), float(r['error'])) for r in rows
                 if r['camera'] == camera and r['method'] == 'lsq' and float(r['h']) == 1.0)
    levels = [j for j, _ in lsq]
    errors = [e for _, e in lsq]
    check(levels == list(range(len(levels))) and len(levels) >= 4, '%s: levels %s' % (camera, levels))
    check(all(a < b for a, b in zip(errors, errors[1:])) and errors[0] > 0,
          '%s: the error grows with the level: %s' % (camera, ', '.join('%.2e' % e for e in errors)))
    if closed:
        check(all(r['error_vs_closed_form'] for r in rows if r['camera'] == camera),
              '%s: every row has its error against the closed form' % camera)
    else:
        check(any(r['camera'] == camera and r['error'] == '' and float(r['h']) == 0.5 for r in rows),
              '%s: level 0 at h 1/2 is the reference' % camera)
for j in range(4):
    check(os.path.getsize(os.path.join(d, 'level_%d.png' % j)) > 1000, 'level_%d.png written' % j)
check('Next:' in open(os.path.join(d, 'table.md')).read(), 'table.md says where to go next')
print('%d passed, %d failed' % (0 if failures else 1, 1 if failures else 0))
sys.exit(1 if failures else 0)
