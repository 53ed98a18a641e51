#!/usr/bin/env python3
"""`wsplat bench --input VOLUME`: run time against error on a real volume (a CT), every row against
one independent reference (spline_quadrature.py: the X-ray of the samples' cubic-spline interpolant
by quadrature on random pixels, no WaveletSplat code).

For each view (ap: rays along +y, lateral: along +x, oblique: along (1, 1, 0.3); up +z, in the
volume's world frame) on an N x N cone beam (`wsplat render --camera-distance D`, view angle 30
degrees) or parallel screen:
  - wsplat at levels 0-3 and grid steps h 1 and 1/2: the median frame of REPEATS (one process per
    step: the pyramid built once), the measured error, the `predicted_error` it reports by default
    and with --model-error;
  - `--level auto --error-budget E` for E in 1e-2, 1e-3, 1e-4: its choice, frame and measured error
    beside the fastest measured configuration that meets E;
  - RTK's Joseph forward projector (itk-rtk, CPU; bench/peers/rtk_joseph.py) and plastimatch's DRR
    ("exact" ray tracing) on the same rays, when installed;
  - with RTK, level 0 h 1 against RTK head to head: ROUNDS rounds (default 5, or
    $WSPLAT_BENCH_ROUNDS), each one wsplat process (a warm-up frame, then one) and one frame of a
    warm RTK process, so that both meet the same load (a shared machine's speed drifts by +-50 %
    over tens of seconds); medians of the rounds and their ratio.
The `--level auto` rows also give the model's prediction time per frame (`time_s.model`: choosing
the level costs this on top of the frame).
Errors are relative L2 over the sampled pixels. Writes DIR/volume_bench.md and volume_bench.csv.

usage: volume_bench.py WSPLAT VOLUME DIR [--hu] [--mu-water W] [--camera-distance D | --cone-beam W]
       [--views ap,lateral,oblique] [--size N] [--repeats K] [--pixels K] [--rtk-python PY] [--rounds R]
"""
import argparse
import csv
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import spline_quadrature as sq  # noqa: E402

VIEWS = {"ap": ((0, 1, 0), (0, 0, 1)), "lateral": ((1, 0, 0), (0, 0, 1)), "oblique": ((1, 1, 0.3), (0, 0, 1))}
BUDGETS = (1e-2, 1e-3, 1e-4)


def vec(v):
    return ",".join("%.17g" % x for x in v)


def screen_axes(direction, up):
    t = np.array(direction, float)
    t /= np.linalg.norm(t)
    y = np.array(up, float)
    y -= np.dot(y, t) * t
    y /= np.linalg.norm(y)
    return t, np.cross(t, y), y


def sampled(image, ref):
    ij = np.array(ref["pixels"])
    return image[ij[:, 1], ij[:, 0]]


def rel_l2(values, ref):
    v = np.array(ref["values"])
    return float(np.linalg.norm(values - v) / np.linalg.norm(v))


def read_image(path):
    data, _, _ = sq.read_meta(path)
    return data[0]


def run_wsplat(a, view, extra, poses, tag):
    """One wsplat process rendering `poses` (dicts over the view); returns the per-pose JSON."""
    direction, up = VIEWS[view]
    pose_file = os.path.join(a.dir, "poses_%s.json" % tag)
    json.dump([dict(direction=list(direction), up=list(up), **p) for p in poses], open(pose_file, "w"))
    out = os.path.join(a.dir, "wsplat_%s_%%03d.mha" % tag)
    cmd = [a.wsplat, "render", a.volume, "--poses", pose_file, "--output", out, "--json", "--size", str(a.size)] + \
        ([] if a.distance > 0 else ["--pixel", "%.17g" % a.pixel]) + a.geometry + extra
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("volume_bench: %s failed:\n%s" % (" ".join(cmd), r.stderr))
    report = json.loads(r.stdout)["poses"]
    for k, p in enumerate(report):
        p["image"] = out % k
    return report


def wsplat_rows(a, view, ref):
    rows = []
    for step in ("1", "0.5"):
        for model in (False, True):
            poses = [dict(level=j) for j in range(4) for _ in range(a.repeats + 1)]
            extra = ["--step", step] + (["--model-error"] if model else [])
            report = run_wsplat(a, view, extra, poses, "%s_h%s_%d" % (view, step, model))
            for j in range(4):
                group = report[j * (a.repeats + 1):(j + 1) * (a.repeats + 1)]
                p = group[-1]
                error = rel_l2(sampled(read_image(p["image"]), ref), ref)
                if not model:
                    rows.append(dict(view=view, method="wsplat", params="level %d h %s" % (j, step), level=j, step=float(step),
                                     frame_s=statistics.median(q["time_s"]["frame"] for q in group[1:]), error=error,
                                     predicted_error=p["predicted_error"], predicted_source=p["predicted_error_source"]))
                else:
                    row = next(r for r in rows if r["level"] == j and r["step"] == float(step))
                    row["model_error"] = p["predicted_error"]
    return rows


def budget_rows(a, view, ref, measured):
    rows = []
    for budget in BUDGETS:
        report = run_wsplat(a, view, ["--error-budget", "%g" % budget], [dict(level="auto")] * (a.repeats + 1),
                            "%s_auto_%g" % (view, budget))
        p = report[-1]
        error = rel_l2(sampled(read_image(p["image"]), ref), ref)
        meeting = [r for r in measured if r["error"] <= budget]
        fastest = min(meeting, key=lambda r: r["frame_s"]) if meeting else None
        rows.append(dict(view=view, budget=budget, level=p["level"], step=p["step"],
                         frame_s=statistics.median(q["time_s"]["frame"] for q in report[1:]),
                         model_s=statistics.median(q["time_s"].get("model", float("nan")) for q in report[1:]), error=error,
                         predicted_error=p["predicted_error"], met=error <= budget,
                         fastest=fastest["params"] if fastest else "-", fastest_s=fastest["frame_s"] if fastest else float("nan")))
    return rows


def peer_volume(a):
    """The volume (attenuation with --hu) as float32 MetaImage with its direction, for the peers."""
    path = os.path.join(a.dir, "peer_volume.mha")
    if os.path.exists(path):
        return path
    data, lin, origin = sq.read_nifti(a.volume) if a.volume.lower().endswith((".nii", ".nii.gz")) else sq.read_meta(a.volume)
    if a.hu:
        data = np.maximum(0.0, a.mu_water * (1.0 + data / 1000.0))
    spacing = np.linalg.norm(lin, axis=0)
    direction = lin / spacing
    if np.allclose(np.abs(direction), np.eye(3)):
        # Axes mirrored by the direction (a NIfTI's -x) are flipped in the data instead: plastimatch
        # drr ignores the TransformMatrix.
        for a_ in range(3):
            if direction[a_, a_] < 0:
                data = np.flip(data, axis=2 - a_)
                origin = origin.copy()
                origin[a_] -= (data.shape[2 - a_] - 1) * spacing[a_]
        direction = np.eye(3)
    rows = direction.T  # MetaIO: row a is the world direction of index axis a
    nz, ny, nx = data.shape
    head = ("ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
            "TransformMatrix = %s\nOffset = %s\nElementSpacing = %s\nDimSize = %d %d %d\n"
            "ElementType = MET_FLOAT\nElementDataFile = LOCAL\n") % (
        " ".join("%.17g" % v for v in rows.ravel()), " ".join("%.17g" % v for v in origin),
        " ".join("%.17g" % v for v in spacing), nx, ny, nz)
    with open(path, "wb") as f:
        f.write(head.encode())
        f.write(data.astype("<f4").tobytes())
    return path


def rtk_row(a, view, ref):
    if not a.rtk_python:
        return None
    direction, up = VIEWS[view]
    t, x, y = screen_axes(direction, up)
    out = os.path.join(a.dir, "rtk_%s.mha" % view)
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "rtk_joseph.py")
    cmd = [a.rtk_python, script, peer_volume(a), out, str(a.size), "%.17g" % ref["pixel"], vec(ref["centre"]), vec(x), vec(y),
           str(a.repeats), "%.17g" % a.distance]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        print("volume_bench: RTK failed: %s" % r.stderr[-400:])
        return None
    report = json.loads(r.stdout.strip().splitlines()[-1])
    return dict(view=view, method="RTK Joseph (itk-rtk, CPU)", params="cone beam" if a.distance > 0 else "parallel",
                frame_s=report["seconds"], error=rel_l2(sampled(read_image(out), ref), ref))


def head_to_head(a, view, ref):
    """Level 0 h 1 and RTK's Joseph in alternating processes, a.rounds rounds: medians and ratio."""
    if not a.rtk_python or a.rounds < 1:
        return None
    direction, up = VIEWS[view]
    t, x, y = screen_axes(direction, up)
    out = os.path.join(a.dir, "rtk_%s_paired.mha" % view)
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "rtk_joseph.py")
    # RTK serves frames from one process (its import costs seconds), warmed up once.
    rtk = subprocess.Popen([a.rtk_python, script, peer_volume(a), out, str(a.size), "%.17g" % ref["pixel"], vec(ref["centre"]),
                            vec(x), vec(y), "serve", "%.17g" % a.distance], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True)
    ours, theirs = [], []
    try:
        if "ready" not in json.loads(rtk.stdout.readline() or "{}"):
            print("volume_bench: RTK failed: %s" % rtk.stderr.read()[-400:])
            return None
        for k in range(a.rounds):
            report = run_wsplat(a, view, ["--step", "1"], [dict(level=0)] * 2, "%s_paired" % view)
            ours.append(report[-1]["time_s"]["frame"])
            rtk.stdin.write("frame\n")
            rtk.stdin.flush()
            theirs.append(json.loads(rtk.stdout.readline())["seconds"])
    finally:
        rtk.stdin.close()
        rtk.wait()
    m, n = statistics.median(ours), statistics.median(theirs)
    return dict(view=view, rounds=a.rounds, wsplat_s=m, rtk_s=n, ratio=m / n, wsplat_all=" ".join("%.3f" % v for v in ours),
                rtk_all=" ".join("%.3f" % v for v in theirs))


def plastimatch_row(a, view, ref):
    if not shutil.which("plastimatch"):
        return None
    direction, up = VIEWS[view]
    t, x, y = screen_axes(direction, up)
    n, cone = a.size, a.distance
    sad = cone if cone > 0 else 1e6
    sid = 2 * sad
    size = n * ref["pixel"] * sid / sad
    normal = -t if cone > 0 else t
    prefix = os.path.join(a.dir, "plastimatch_%s_" % view)
    cmd = ["plastimatch", "drr", "-I", peer_volume(a), "-O", prefix, "-t", "pfm", "-r", "%d %d" % (n, n),
           "-z", "%.17g %.17g" % (size, size), "-c", "%.17g %.17g" % (0.5 * (n - 1), 0.5 * (n - 1)),
           "-o", " ".join("%.17g" % v for v in ref["centre"]), "-n", " ".join("%.17g" % v for v in normal),
           "--vup", " ".join("%.17g" % v for v in y), "--sad", "%.17g" % sad, "--sid", "%.17g" % sid, "-P", "none", "-i", "exact"]
    times = []
    for _ in range(a.repeats):
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            print("volume_bench: plastimatch failed: %s" % r.stderr[-400:])
            return None
        times += [float(line.split(":")[1].split()[0]) for line in r.stdout.splitlines() if line.startswith("Total time:")]
    with open(prefix + "0000.pfm", "rb") as f:
        f.readline()  # "Pf"
        w, h = (int(v) for v in f.readline().split())
        scale = float(f.readline())
        raw = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4").reshape(h, w)
    # plastimatch's rows run the other way; its output is in cm for mm input (x 10); parallel
    # screens also reverse the columns (the source on the other side).
    image = 10.0 * (raw[::-1] if cone > 0 else raw[::-1, ::-1])
    return dict(view=view, method="plastimatch drr, exact (CPU)", params="cone beam" if cone > 0 else "point source at 1e6",
                frame_s=statistics.median(times) if times else float("nan"), error=rel_l2(sampled(image, ref), ref))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("wsplat")
    p.add_argument("volume")
    p.add_argument("dir")
    p.add_argument("--hu", action="store_true")
    p.add_argument("--mu-water", type=float, default=0.0193)
    p.add_argument("--camera-distance", type=float, default=0.0)
    p.add_argument("--cone-beam", type=float, default=0.0, help="camera distance in volume widths")
    p.add_argument("--views", default="ap,lateral,oblique")
    p.add_argument("--size", type=int, default=512)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--pixels", type=int, default=3000)
    p.add_argument("--rtk-python", default="")
    p.add_argument("--rounds", type=int, default=int(os.environ.get("WSPLAT_BENCH_ROUNDS", "5")),
                   help="head-to-head rounds against RTK (0: none; default $WSPLAT_BENCH_ROUNDS or 5)")
    a = p.parse_args()
    os.makedirs(a.dir, exist_ok=True)
    views = a.views.split(",")
    for v in views:
        if v not in VIEWS:
            sys.exit("volume_bench: unknown view %s (ap, lateral, oblique)" % v)
    data, lin, origin = sq.read_nifti(a.volume) if a.volume.lower().endswith((".nii", ".nii.gz")) else sq.read_meta(a.volume)
    nx = np.array([data.shape[2], data.shape[1], data.shape[0]], float)
    corners = np.array([[i, j, k] for i in (0, nx[0] - 1) for j in (0, nx[1] - 1) for k in (0, nx[2] - 1)]) @ lin.T + origin
    width = float((corners.max(axis=0) - corners.min(axis=0)).max())
    a.distance = a.camera_distance if a.camera_distance > 0 else a.cone_beam * width
    # --mu-water only with --hu: wsplat render refuses it on values read as they are.
    a.geometry = (["--camera-distance", "%.17g" % a.distance] if a.distance > 0 else []) + \
        (["--hu", "--mu-water", "%.17g" % a.mu_water] if a.hu else [])
    rows, budgets, pairs = [], [], []
    for view in views:
        direction, up = VIEWS[view]
        ref_path = os.path.join(a.dir, "reference_%s.json" % view)
        args = [a.volume, ref_path, "--direction", vec(direction), "--up", vec(up), "--size", str(a.size),
                "--pixels", str(a.pixels), "--mu-water", "%.17g" % a.mu_water] + (["--hu"] if a.hu else []) + \
            (["--camera-distance", "%.17g" % a.distance] if a.distance > 0 else [])
        print("[volume_bench] %s: the reference (%d pixels)" % (view, a.pixels), flush=True)
        sys.argv = ["spline_quadrature.py"] + args
        sq.main()
        ref = json.load(open(ref_path))
        t, x, y = screen_axes(direction, up)
        ref["centre"] = 0.5 * (corners.min(axis=0) + corners.max(axis=0))
        a.pixel = ref["pixel"]  # the reference's pixel, given to wsplat too (the same default for cone beams)
        print("[volume_bench] %s: wsplat levels 0-3, h 1 and 1/2" % view, flush=True)
        measured = wsplat_rows(a, view, ref)
        rows += measured
        print("[volume_bench] %s: --level auto" % view, flush=True)
        budgets += budget_rows(a, view, ref, measured)
        print("[volume_bench] %s: peers" % view, flush=True)
        for peer in (rtk_row(a, view, ref), plastimatch_row(a, view, ref)):
            if peer:
                rows.append(peer)
        pair = head_to_head(a, view, ref)
        if pair:
            print("[volume_bench] %s: head to head against RTK, %d rounds" % (view, a.rounds), flush=True)
            pairs.append(pair)
    keys = ["view", "method", "params", "frame_s", "error", "predicted_error", "model_error", "predicted_source"]
    with open(os.path.join(a.dir, "volume_bench.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)
    fmt = lambda v: "-" if v is None or (isinstance(v, float) and math.isnan(v)) else ("%.3g" % v if isinstance(v, float) else str(v))
    lines = ["# wsplat bench --input %s" % os.path.basename(a.volume), "",
             "%s, %d x %d pixels, %s; errors: relative L2 on %d random pixels against the spline interpolant's "
             "X-ray by quadrature (bench/peers/spline_quadrature.py); frames: medians of %d." % (
                 "cone beam, source %.0f from the centre" % a.distance if a.distance > 0 else "parallel", a.size, a.size,
                 "attenuation from HU (mu_water %g)" % a.mu_water if a.hu else "values as read", a.pixels, a.repeats), "",
             "| view | method | configuration | frame (s) | error | predicted_error (default) | with --model-error |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append("| %s | %s | %s | %s | %s | %s | %s |" % (r["view"], r["method"], r["params"], fmt(r["frame_s"]), fmt(r["error"]),
                                                           fmt(r.get("predicted_error")), fmt(r.get("model_error"))))
    lines += ["", "`--level auto --error-budget E` against the fastest measured configuration that meets E:", "",
              "| view | E | choice | frame (s) | model (s) | error | met | fastest meeting E | its frame (s) |",
              "|---|---|---|---|---|---|---|---|---|"]
    for b in budgets:
        lines.append("| %s | %g | level %d h %g | %s | %s | %s | %s | %s | %s |" % (
            b["view"], b["budget"], b["level"], b["step"], fmt(b["frame_s"]), fmt(b["model_s"]), fmt(b["error"]),
            "yes" if b["met"] else "no", b["fastest"], fmt(b["fastest_s"])))
    if pairs:
        lines += ["", "Level 0 h 1 against RTK's Joseph head to head (alternating processes, medians of the rounds):", "",
                  "| view | rounds | wsplat (s) | RTK (s) | ratio | wsplat's frames | RTK's frames |", "|---|---|---|---|---|---|---|"]
        for q in pairs:
            lines.append("| %s | %d | %s | %s | %.2f | %s | %s |" % (q["view"], q["rounds"], fmt(q["wsplat_s"]), fmt(q["rtk_s"]),
                                                                q["ratio"], q["wsplat_all"], q["rtk_all"]))
    open(os.path.join(a.dir, "volume_bench.md"), "w").write("\n".join(lines) + "\n")
    with open(os.path.join(a.dir, "volume_bench_budget.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(budgets[0].keys()) if budgets else ["view"])
        w.writeheader()
        for b in budgets:
            w.writerow(b)
    if pairs:
        with open(os.path.join(a.dir, "volume_bench_paired.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(pairs[0].keys()))
            w.writeheader()
            for q in pairs:
                w.writerow(q)
    print("\n".join(lines))
    print("wrote %s/volume_bench.md, volume_bench.csv, volume_bench_budget.csv%s" % (a.dir, ", volume_bench_paired.csv" if pairs else ""))


if __name__ == "__main__":
    main()
