#!/usr/bin/python3
"""Error model and budget chooser of `wsplat render --level auto` against measured errors
(docs/budget.md). For one INPUT and view: every level 0-3 and grid step h in [1/4, 2] is rendered
(--model-error), its error measured against level 0 at h = 1/8 (relative L2 of the .vti images),
and for each budget E the choice of --level auto is compared with the fastest configuration that
meets E. Frame times: median of 3. Needs VTK's Python (Debian's /usr/bin/python3).

usage: bench/eval_budget.py INPUT [--direction x,y,z] [--size N] [--wsplat build/bin/wsplat]
"""
import argparse, json, math, os, subprocess, sys, tempfile

import vtk


def load(path):
    r = vtk.vtkXMLImageDataReader()
    r.SetFileName(path)
    r.Update()
    a = r.GetOutput().GetPointData().GetScalars()
    return [a.GetValue(i) for i in range(a.GetNumberOfTuples())]


def rel_l2(a, b):
    num = sum((x - y) ** 2 for x, y in zip(a, b))
    den = sum(y * y for y in b)
    return math.sqrt(num / den) if den > 0 else math.sqrt(num)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("input")
    p.add_argument("--direction", default="0.48,-0.36,0.8")
    p.add_argument("--size", default="384")
    p.add_argument("--wsplat", default=os.path.join(os.path.dirname(__file__), "..", "build", "bin", "wsplat"))
    a = p.parse_args()
    tmp = tempfile.mkdtemp()
    out, ref = os.path.join(tmp, "c.vti"), os.path.join(tmp, "ref.vti")

    def render(args, path=out):
        r = subprocess.run([a.wsplat, "render", a.input, "--size", a.size, "--direction", a.direction, "--json",
                            "--output", path] + args, capture_output=True, text=True, check=True)
        return json.loads(r.stdout)

    # The reference: level 0 on a grid of step 1/8, finer than every configuration measured.
    render(["--level", "0", "--step", "0.125"], ref)
    reference = load(ref)
    steps = ["0.25", "0.3333333", "0.5", "0.6666667", "0.75", "1", "1.3333333", "1.5", "2"]
    rows = []
    print("| level | h | measured | model | model / measured | frame (ms) |")
    print("|---|---|---|---|---|---|")
    for j in range(4):
        for h in steps:
            times = []
            for _ in range(3):
                d = render(["--level", str(j), "--step", h, "--model-error"])
                times.append(d["time_s"]["frame"])
            e = rel_l2(load(out), reference)
            t = sorted(times)[1]
            rows.append((j, float(h), e, d["model_error"], t))
            print("| %d | %.3g | %.3g | %.3g | %s | %.2f |" % (j, float(h), e, d["model_error"],
                  "%.2f" % (d["model_error"] / e) if e > 0 else "ref", 1e3 * t))
    print()
    print("| E | chosen (level, h) | measured | model | frame (ms) | fastest meeting E | its frame (ms) | ratio |")
    print("|---|---|---|---|---|---|---|---|")
    for E in [1e-2, 3e-3, 1e-3, 3e-4, 1e-4]:
        times = []
        for _ in range(3):
            d = render(["--level", "auto", "--error-budget", str(E)])
            times.append(d["time_s"]["frame"])
        e, t = rel_l2(load(out), reference), sorted(times)[1]
        ok = [r for r in rows if 0 < r[2] <= E]
        f = min(ok, key=lambda r: r[4]) if ok else None
        print("| %.0e | %d, %.3g | %.3g | %.3g | %.2f | %s | %s | %s |" % (E, d["level"], d["step"], e, d["model_error"],
              1e3 * t, "%d, %.3g (%.3g)" % (f[0], f[1], f[2]) if f else "none", "%.2f" % (1e3 * f[4]) if f else "",
              "%.2f" % (t / f[4]) if f else ""))


if __name__ == "__main__":
    sys.exit(main())
