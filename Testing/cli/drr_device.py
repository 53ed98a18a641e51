# The geometry of real X-ray devices (issue 39) through `wsplat render`, `--poses` and
# `--rtk-geometry`: isocentre, source-to-detector distance, W x H detectors, du != dv, principal
# points, 3 x 4 projection matrices and RTK circular geometry files, each against the closed-form
# X-ray along rays built from the options' contract (device_reference.py), never from wsplat's JSON.
# Usage: drr_device.py path/to/wsplat TMPDIR
import json
import os
import subprocess
import sys

import numpy as np
import vtk
from vtk.util import numpy_support as ns

import drr_common
from device_reference import (DEVICES, LEVEL0, LEVEL2, closed_form, frame, pinhole_reference, rel,
                              rtk_matrix, rtk_rotation, textbook, write_volume)

W, T = sys.argv[1], sys.argv[2]
VOL = T + '/blobs.mha'
write_volume(VOL)


def options(dev):
    o = ['--direction', '%r,%r,%r' % tuple(dev['direction']), '--up', '%r,%r,%r' % tuple(dev['up']),
         '--camera-distance', repr(dev['sid'])]
    if 'sdd' in dev:
        o += ['--source-to-detector', repr(dev['sdd']), '--pixel', '%r,%r' % dev['pixel']]
    o += ['--size', '%d,%d' % dev.get('size', (96, 96))]
    if 'isocenter' in dev:
        o += ['--isocenter', '%r,%r,%r' % tuple(dev['isocenter'])]
    if 'pp' in dev:
        o += ['--principal-point', '%r,%r' % dev['pp']]
    return o


def load(path):
    r = vtk.vtkXMLImageDataReader()
    r.SetFileName(path)
    r.Update()
    o = r.GetOutput()
    nx, ny, _ = o.GetDimensions()
    return ns.vtk_to_numpy(o.GetPointData().GetScalars()).astype(np.float64).reshape(ny, nx), o


def render(args, code=0):
    return drr_common.run([W, 'render', VOL] + args, code)


for name, dev in DEVICES:
    P, wh = textbook(dev)
    ref = pinhole_reference(P, wh)
    d = json.loads(render(options(dev) + ['--output', T + '/dev.vti', '--json', '--skip-fraction', '0']).stdout)
    ours, image = load(T + '/dev.vti')
    e0 = rel(ours, ref)
    assert ours.shape == (wh[1], wh[0]), ours.shape
    # The written spacing is the detector's pixel (du, dv at the SDD).
    du, dv = dev['pixel'] if 'sdd' in dev else (d['geometry']['pixel_size'][0], d['geometry']['pixel_size'][1])
    assert np.allclose(image.GetSpacing()[:2], (du, dv), rtol=1e-12), (image.GetSpacing(), du, dv)
    # The reported matrix is the device's, up to the scale of a homogeneous matrix.
    Q = np.array(d['geometry']['projection_matrix']).reshape(3, 4)
    assert np.allclose(Q * (P[2, 2] / Q[2, 2]), P, rtol=1e-8, atol=1e-8 * np.abs(P).max()), (Q, P)
    # Level 2 of the same device.
    render(options(dev) + ['--output', T + '/dev2.vti', '--level', '2', '--skip-fraction', '0'])
    e2 = rel(load(T + '/dev2.vti')[0], ref)
    # The same rays as one projection matrix.
    mat = ','.join(repr(v) for v in P.ravel())
    render(['--projection-matrix', mat, '--size', '%d,%d' % wh, '--output', T + '/mat.vti', '--skip-fraction', '0'])
    em = rel(load(T + '/mat.vti')[0], ref)
    print('%-28s level 0 %.2e, level 2 %.2e, --projection-matrix %.2e' % (name, e0, e2, em))
    assert e0 <= LEVEL0 and em <= LEVEL0 and e2 <= LEVEL2, (name, e0, e2, em)

# The reference sees small mistakes: the last device's principal point 0.1 pixel off is far outside.
P, wh = textbook(dict(DEVICES[-1][1], pp=(199.6, 74.5)))
bad = rel(load(T + '/dev.vti')[0], pinhole_reference(P, wh))
print('principal point 0.1 pixel off: %.2e (must exceed 10x the tolerance)' % bad)
assert bad > 10 * LEVEL0, bad

# --poses: the device keys and a projection_matrix, each equal to its own render.
all_dev = DEVICES[-1][1]
P, wh = textbook(all_dev)
poses = [dict(direction=all_dev['direction'], up=all_dev['up'], camera_distance=all_dev['sid'],
              source_to_detector=all_dev['sdd'], size=list(all_dev['size']), pixel=list(all_dev['pixel']),
              isocenter=list(all_dev['isocenter']), principal_point=list(all_dev['pp'])),
         dict(projection_matrix=P.tolist(), size=list(wh)),
         dict(direction=[1, 0, 0], up=[0, 0, 1], size=[64, 40], pixel=[1.9, 2.3], isocenter=[3, 2, 1],
              principal_point=[20, 25])]
json.dump(poses, open(T + '/poses.json', 'w'))
rep = json.loads(render(['--poses', T + '/poses.json', '--output', T + '/pose_%d.vti', '--json',
                         '--skip-fraction', '0']).stdout)
assert rep['pose_count'] == 3
for k in (0, 1):
    e = rel(load(T + '/pose_%d.vti' % k)[0], pinhole_reference(P, wh))
    print('--poses pose %d: %.2e against the closed form' % (k, e))
    assert e <= LEVEL0, e
assert rep['poses'][2]['geometry']['projection'] == 'parallel' and rep['poses'][2]['size'] == [64, 40]
# The parallel pose: pixel (i, j) at isocentre + (i - pp_i) du x + (j - pp_j) dv y, rays along t.
t, x, y = frame((1, 0, 0), (0, 0, 1))
jj, ii = np.meshgrid(np.arange(40), np.arange(64), indexing='ij')
pts = np.array([3, 2, 1.0]) + ((ii - 20) * 1.9).ravel()[:, None] * x + ((jj - 25) * 2.3).ravel()[:, None] * y
ref = closed_form(pts, np.tile(t, (pts.shape[0], 1))).reshape(40, 64)
e = rel(load(T + '/pose_2.vti')[0], ref)
print('--poses parallel 64 x 40, du 1.9, dv 2.3, principal point off: %.2e' % e)
assert e <= LEVEL0, e


# --rtk-geometry: 8 projections with offsets and out-of-plane angles, written in RTK's format (the
# <Matrix> by RTK's documented formula; wsplat checks it), the isocentre at the world origin.
SID, SDD = 400.0, 600.0
DW, DH, DU, DV = 160, 120, 1.1, 1.3
projections = []
for k in range(8):
    projections.append(dict(SID=SID, SDD=SDD, GantryAngle=45.0 * k + 7.5, OutOfPlaneAngle=(-6.0, 4.0)[k % 2],
                            InPlaneAngle=3.0 * k - 9.0, SourceOffsetX=5.0 - k, SourceOffsetY=-3.0 + 0.5 * k,
                            ProjectionOffsetX=12.0 - 2.5 * k, ProjectionOffsetY=-8.0 + 2.0 * k))
xml = ['<?xml version="1.0"?>', '<!DOCTYPE RTKGEOMETRY>', '<RTKThreeDCircularGeometry version="3">',
       '  <SourceToIsocenterDistance>%r</SourceToIsocenterDistance>' % SID,
       '  <SourceToDetectorDistance>%r</SourceToDetectorDistance>' % SDD]
for p in projections:
    xml.append('  <Projection>')
    for key in ('GantryAngle', 'OutOfPlaneAngle', 'InPlaneAngle', 'SourceOffsetX', 'SourceOffsetY',
                'ProjectionOffsetX', 'ProjectionOffsetY'):
        xml.append('    <%s>%r</%s>' % (key, p[key], key))
    xml.append('    <Matrix>\n' + '\n'.join('      ' + ' '.join('%.17g' % v for v in row) for row in rtk_matrix(p))
               + '\n    </Matrix>')
    xml.append('  </Projection>')
xml.append('</RTKThreeDCircularGeometry>')
open(T + '/rtk.xml', 'w').write('\n'.join(xml) + '\n')
rep = json.loads(render(['--rtk-geometry', T + '/rtk.xml', '--size', '%d,%d' % (DW, DH), '--pixel', '%r,%r' % (DU, DV),
                         '--output', T + '/rtk_%02d.vti', '--json', '--skip-fraction', '0']).stdout)
assert rep['pose_count'] == 8, rep['pose_count']
worst = 0
for k, p in enumerate(projections):
    back = rtk_rotation(p['GantryAngle'], p['OutOfPlaneAngle'], p['InPlaneAngle']).T  # rotated -> fixed
    source = back @ np.array([p['SourceOffsetX'], p['SourceOffsetY'], SID])
    jj, ii = np.meshgrid(np.arange(DH), np.arange(DW), indexing='ij')
    u = p['ProjectionOffsetX'] - 0.5 * (DW - 1) * DU + DU * ii.ravel()
    v = p['ProjectionOffsetY'] - 0.5 * (DH - 1) * DV + DV * jj.ravel()
    det = np.stack([u, v, np.full(u.size, SID - SDD)], axis=1) @ back.T
    dirs = det - source
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    ref = closed_form(source, dirs).reshape(DH, DW)
    ours, image = load(T + '/rtk_%02d.vti' % k)
    assert np.allclose(image.GetSpacing()[:2], (DU, DV)), image.GetSpacing()
    worst = max(worst, rel(ours, ref))
print('--rtk-geometry, 8 projections with offsets and out-of-plane angles: worst %.2e against the closed form' % worst)
assert worst <= LEVEL0, worst

# Bad values: exit 1 or 2, a message naming the option, nothing written.
singular = ','.join(['1', '0', '0', '0', '0', '1', '0', '0', '1', '1', '0', '5'])
skewed = P.copy()
skewed[0] += 3 * skewed[1]
bad_xml = T + '/bad.xml'
cases = [(['--size', '0,5'], '--size'), (['--size', '12,7,3'], '--size'), (['--pixel', '-1,2'], '--pixel'),
         (['--camera-distance', '100', '--source-to-detector', '0', '--pixel', '1'], '--source-to-detector'),
         (['--source-to-detector', '150'], '--camera-distance'),
         (['--camera-distance', '100', '--source-to-detector', '150'], 'pixel'),
         (['--principal-point', 'nan,3'], '--principal-point'), (['--principal-point', '3'], '--principal-point'),
         (['--isocenter', '1,2'], '--isocenter'), (['--projection-matrix', '1,2,3'], '--projection-matrix'),
         (['--projection-matrix', singular], 'singular'),
         (['--projection-matrix', ','.join(repr(v) for v in skewed.ravel()), '--size', '%d,%d' % wh], 'skew'),
         (['--projection-matrix', mat, '--direction', '1,0,0'], '--direction'),
         (['--camera-distance', '10', '--size', '32'], 'inside'),
         (['--rtk-geometry', T + '/missing.xml', '--pixel', '1', '--output', T + '/bad_%d.vti'], 'missing.xml'),
         (['--rtk-geometry', T + '/rtk.xml', '--output', T + '/bad_%d.vti'], '--pixel'),
         (['--rtk-geometry', bad_xml, '--pixel', '1', '--output', T + '/bad_%d.vti'], 'XML'),
         (['--rtk-geometry', T + '/rtk.xml', '--pixel', '1', '--output', T + '/bad.vti'], '%d')]
open(bad_xml, 'w').write('<RTKThreeDCircularGeometry><Projection><GantryAngle>1</Gantry')
for args, word in cases:
    out = [] if any(a.startswith('--output') for a in args) else ['--output', T + '/bad.vti']
    p = subprocess.run([W, 'render', VOL] + args + out, capture_output=True, text=True)
    assert p.returncode in (1, 2), (args, p.returncode, p.stderr)
    assert word in p.stderr, (args, word, p.stderr)
    assert not os.path.exists(T + '/bad.vti') and not os.path.exists(T + '/bad_0.vti'), args
# RTK files that are wrong in their content.
for change, word in [(lambda s: s.replace('<GantryAngle>7.5</GantryAngle>', '<GantryAngle>8.5</GantryAngle>'), 'Matrix'),
                     (lambda s: s.replace('<SourceToDetectorDistance>600.0</SourceToDetectorDistance>',
                                          '<SourceToDetectorDistance>0</SourceToDetectorDistance>'), 'parallel'),
                     (lambda s: s.replace('<Projection>', '<Projection><RadiusCylindricalDetector>600</RadiusCylindricalDetector>', 1), 'cylindrical'),
                     (lambda s: s.replace('<InPlaneAngle>-9.0</InPlaneAngle>', '<InPlaneAngel>-9.0</InPlaneAngel>'), 'InPlaneAngel')]:
    open(bad_xml, 'w').write(change(open(T + '/rtk.xml').read()))
    p = subprocess.run([W, 'render', VOL, '--rtk-geometry', bad_xml, '--pixel', '1', '--output', T + '/bad_%d.vti'],
                       capture_output=True, text=True)
    assert p.returncode == 1 and word in p.stderr, (word, p.returncode, p.stderr)
    assert not os.path.exists(T + '/bad_0.vti')
print('bad geometry refused with a message naming it')

print('device geometry checks passed')
