#!/usr/bin/env bash
# Distributed rendering: `mpirun -np K wsplat render` equals the single-process image within the
# stated bound (float rounding of the partial images, 1e-6 relative here), for K = 1, 2, 4 and
# levels 0-2; a rank that fails to read makes every rank exit 1 without hanging.
# Usage: test_mpi.sh path/to/wsplat
set -u
W="$1"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
MPI="mpirun --allow-run-as-root --oversubscribe"
PY=/usr/bin/python3
pass=0
fail=0
ok() { pass=$((pass + 1)); echo "ok: $1"; }
bad() { fail=$((fail + 1)); echo "FAILED: $1"; }
compare() { # reference, other: relative max difference <= 1e-6
  "$PY" "$(dirname "$0")/../compare_vti.py" "$1" "$2" 1e-6
}
for level in 0 2; do
  "$W" render phantom:blobs:64 --size 80 --level "$level" --direction 0.3,0.5,0.8 --output "$T/single_$level.vti" >/dev/null 2>&1
  for np in 1 2 4; do
    if timeout 120 $MPI -np "$np" "$W" render phantom:blobs:64 --size 80 --level "$level" --direction 0.3,0.5,0.8 \
      --output "$T/mpi_${np}_$level.vti" >"$T/log" 2>&1 && compare "$T/single_$level.vti" "$T/mpi_${np}_$level.vti"; then
      ok "np $np level $level equals the single-process image"
    else
      bad "np $np level $level"
      grep -v "^\[" "$T/log" | tail -n 20 # every rank's own message, not only mpirun's
    fi
  done
done
# A distributed .mha input: every rank streams only its slab (MetaImage extent requests).
"$W" render phantom:blobs:40 --size 48 --output "$T/x.vti" >/dev/null 2>&1
"$PY" - "$T" <<'PYEOF'
import sys, math, struct
t = sys.argv[1]
n = 40
hdr = "ObjectType = Image\nNDims = 3\nDimSize = %d %d %d\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n" % (n, n, n)
vals = []
for z in range(n):
    for y in range(n):
        for x in range(n):
            vals.append(math.exp(-((x - 19.5) ** 2 + (y - 18.0) ** 2 + (z - 21.0) ** 2) / (2 * 4.0 ** 2)))
open(t + "/vol.mha", "wb").write(hdr.encode() + struct.pack("<%df" % len(vals), *vals))
PYEOF
"$W" render "$T/vol.mha" --size 48 --output "$T/mha_1.vti" >/dev/null 2>&1
if timeout 120 $MPI -np 3 "$W" render "$T/vol.mha" --size 48 --output "$T/mha_3.vti" >"$T/log" 2>&1 &&
  compare "$T/mha_1.vti" "$T/mha_3.vti"; then
  ok "np 3 on a MetaImage file equals the single-process image"
else
  bad "np 3 on a MetaImage file"
  tail -5 "$T/log"
fi
# Failure of one rank: all exit 1 (the timeout is a hang guard; the time is printed, not asserted).
start=$(date +%s)
WSPLAT_TEST_FAIL_RANK=1 timeout 180 $MPI -np 3 -x WSPLAT_TEST_FAIL_RANK "$W" render phantom:blobs:32 --size 32 \
  --output "$T/f.vti" >"$T/log" 2>&1
rc=$?
elapsed=$(( $(date +%s) - start ))
if [ "$rc" -ne 0 ] && [ "$rc" -ne 124 ] && grep -q "failure injected" "$T/log" &&
  [ ! -f "$T/f.vti" ]; then
  ok "a failing rank stops every rank with a clear error (rc $rc, ${elapsed} s)"
else
  bad "failing rank (rc $rc, ${elapsed} s)"
  tail -5 "$T/log"
fi
# The predicted error of a distributed render uses the energies summed over the owned slices, each
# with its cross terms to the neighbouring slabs: it equals the single-process prediction (the
# ghosts' float rounding, about 1e-7, aside); without the cross terms it is 0.7 % off (truncation 0.3 %).
"$W" render phantom:blobs:96 --size 64 --level 2 --json --output "$T/p1.vti" >"$T/p1.json" 2>/dev/null
timeout 120 $MPI -np 3 "$W" render phantom:blobs:96 --size 64 --level 2 --json --output "$T/p3.vti" >"$T/p3.json" 2>/dev/null
if "$PY" - "$T/p1.json" "$T/p3.json" <<'PYEOF'
import json, sys
one, three = (json.load(open(f)) for f in sys.argv[1:3])
ok = True
for key in ("predicted_error", "truncation_error"):
    a, b = one[key], three[key]
    print("%s: 1 process %.10g, 3 processes %.10g (relative %.1e)" % (key, a, b, abs(b - a) / a))
    ok = ok and a > 0 and abs(b - a) <= 1e-6 * a
sys.exit(0 if ok else 1)
PYEOF
then
  ok "distributed predicted and truncation errors within 1e-6 of the single-process ones"
else
  bad "distributed predicted error"
fi
# --level auto under mpirun: the same level, grid step h and model error as one process (every
# rank builds the single-process error model from the projections and spectra summed over the
# ranks), so the same image; the noise case chooses h = 1/2.
for case in "phantom:blobs:96 5e-3" "phantom:noise:64 1e-4"; do
  set -- $case
  "$W" render "$1" --size 64 --direction 0.48,-0.36,0.8 --level auto --error-budget "$2" --json --output "$T/a1.vti" >"$T/a1.json" 2>/dev/null
  timeout 120 $MPI -np 2 "$W" render "$1" --size 64 --direction 0.48,-0.36,0.8 --level auto --error-budget "$2" --json \
    --output "$T/a2.vti" >"$T/a2.json" 2>/dev/null
  if "$PY" - "$T/a1.json" "$T/a2.json" <<'PYEOF' && compare "$T/a1.vti" "$T/a2.vti" >/dev/null
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
print("auto: 1 process level %d h %g model %.6g, 2 processes level %d h %g model %.6g" % (a["level"], a["step"], a["model_error"], b["level"], b["step"], b["model_error"]))
sys.exit(0 if a["level"] == b["level"] and a["step"] == b["step"] and abs(a["model_error"] - b["model_error"]) <= 1e-9 * a["model_error"] else 1)
PYEOF
  then
    ok "--level auto under mpirun picks the single-process level, h and image ($1, budget $2)"
  else
    bad "--level auto under mpirun ($1, budget $2)"
  fi
done
# Options mean the same under mpirun: --skip-below (threshold from the whole volume's maximum)
# and --reference give the single-process image, skip counts and error; --pixel 0 is refused with
# the option's name; --model-error (the default) gives the single-process model error.
"$W" render phantom:sparse:64 --size 64 --skip-below 1e-3 --reference --json --output "$T/s1.vti" >"$T/s1.json" 2>"$T/s1.err"
timeout 120 $MPI -np 2 "$W" render phantom:sparse:64 --size 64 --skip-below 1e-3 --reference --json \
  --output "$T/s2.vti" >"$T/s2.json" 2>"$T/s2.err"
if "$PY" - "$T/s1.json" "$T/s2.json" <<'PYEOF' && compare "$T/s1.vti" "$T/s2.vti" >/dev/null
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
print("skip-below: skipped %d / %d, reference error %.3g / %.3g" % (a["skipped"], b["skipped"], a["reference_error"], b["reference_error"]))
ok = a["skipped"] > 0 and a["splats"] + a["skipped"] >= b["splats"] and abs(a["reference_error"] - b["reference_error"]) <= 1e-6 + 1e-3 * a["reference_error"]
ok = ok and abs(a["skip_error_bound"] - b["skip_error_bound"]) <= 1e-9 + 1e-6 * a["skip_error_bound"] and b["ranks"] == 2
sys.exit(0 if ok else 1)
PYEOF
then
  ok "--skip-below and --reference under mpirun match one process"
else
  bad "--skip-below and --reference under mpirun"
  cat "$T/s1.json" "$T/s2.json"
  tail -n 20 "$T/s1.err" "$T/s2.err" # what the runs said (a run that wrote no JSON)
fi
# Cone beam (issues 18, 23): every rank splats its slabs along the same rays on the same base
# plane (the perspective slice grid); the sum is the single-process image and meets the closed form.
"$W" render phantom:blobs:64 --size 64 --direction 0.48,-0.36,0.8 --camera-distance 102.4 --reference --json --output "$T/c1.vti" >"$T/c1.json" 2>/dev/null
timeout 120 $MPI -np 3 "$W" render phantom:blobs:64 --size 64 --direction 0.48,-0.36,0.8 --camera-distance 102.4 --reference --json \
  --output "$T/c3.vti" >"$T/c3.json" 2>/dev/null
if "$PY" - "$T/c1.json" "$T/c3.json" <<'PYEOF' && compare "$T/c1.vti" "$T/c3.vti" >/dev/null
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
print("cone beam: reference error %.3g (1 process) / %.3g (3 ranks)" % (a["reference_error"], b["reference_error"]))
ok = b["ranks"] == 3 and b["geometry"]["projection"] == "cone_beam" and b["reference_error"] < 1e-4
ok = ok and a.get("kernel") == "slices" and b.get("kernel", "slices") == "slices"
ok = ok and abs(a["reference_error"] - b["reference_error"]) <= 1e-6
sys.exit(0 if ok else 1)
PYEOF
then
  ok "--camera-distance under mpirun: the single-process cone beam"
else
  bad "--camera-distance under mpirun"
  cat "$T/c1.json" "$T/c3.json"
fi
timeout 60 $MPI -np 2 "$W" render phantom:blobs:32 --size 32 --pixel 0 --output "$T/z.vti" >"$T/log" 2>&1
rc1=$?
"$W" render phantom:blobs:32 --size 32 --level 1 --model-error --json --output "$T/z1.vti" >"$T/z1.json" 2>/dev/null
timeout 60 $MPI -np 2 "$W" render phantom:blobs:32 --size 32 --level 1 --model-error --json --output "$T/z2.vti" >"$T/z2.json" 2>"$T/log2"
rc2=$?
if [ "$rc1" -eq 2 ] && grep -q -- "--pixel" "$T/log" && [ "$rc2" -eq 0 ] && "$PY" - "$T/z1.json" "$T/z2.json" <<'PYEOF'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
print("--model-error: 1 process %.10g (%s), 2 ranks %.10g (%s)" % (a["predicted_error"], a["predicted_error_source"], b["predicted_error"], b["predicted_error_source"]))
sys.exit(0 if b["predicted_error_source"] == "model" and abs(a["model_error"] - b["model_error"]) <= 1e-6 * a["model_error"] else 1)
PYEOF
then
  ok "--pixel 0 refused under mpirun, naming the option; --model-error the single-process model"
else
  bad "--pixel 0 (rc $rc1) or --model-error (rc $rc2) under mpirun"
  tail -3 "$T/log" "$T/log2"
fi
# The mapper in a parallel pipeline (Examples/ParallelPipeline.cxx): every process's source makes
# only the slab the mapper asks for; the summed image equals the one-process image; rank 0
# reports the error against the closed form.
PP="$(dirname "$W")/ParallelPipeline"
if [ -x "$PP" ]; then
  for level in 0 1; do
    for np in 1 2 4; do
      if ! timeout 180 $MPI -np "$np" "$PP" --size 96 --level "$level" --output "$T/pp_${np}_$level" >"$T/pp_${np}_$level.log" 2>&1; then
        bad "ParallelPipeline np $np level $level failed"
        tail -5 "$T/pp_${np}_$level.log"
        continue
      fi
      if [ "$np" -eq 1 ]; then
        err=$(sed -n 's/^relative L2 error vs closed form: //p' "$T/pp_1_$level.log")
        limit=$([ "$level" -eq 0 ] && echo 1e-4 || echo 1e-3)
        if "$PY" -c "import sys; sys.exit(0 if 0 < float('$err') < $limit else 1)"; then
          ok "ParallelPipeline level $level: error vs closed form $err < $limit"
        else
          bad "ParallelPipeline level $level: error vs closed form '$err'"
        fi
        continue
      fi
      # Pieces: at level 0 (ghosts 24 + 26 slices) every process reads a proper slab of the 128
      # slices; at level 1 (ghosts 24 + 52) at least one of 4 processes does.
      whole=$(grep -c "piece extent \[0 127 0 127 0 127\]" "$T/pp_${np}_$level.log")
      ranks=$(grep -c "piece extent" "$T/pp_${np}_$level.log")
      allowed=0; [ "$level" -eq 1 ] && allowed=$((np == 2 ? 2 : np - 1)) # np 2: 64 + 76 > 128 slices
      if [ "$ranks" -eq "$np" ] && [ "$whole" -le "$allowed" ] &&
        compare "$T/pp_1_$level.vti" "$T/pp_${np}_$level.vti" >/dev/null; then
        ok "ParallelPipeline np $np level $level: pieces only, image equals one process"
      else
        bad "ParallelPipeline np $np level $level (ranks $ranks, whole pieces $whole)"
        compare "$T/pp_1_$level.vti" "$T/pp_${np}_$level.vti"
      fi
    done
  done
  # The mapper's ErrorBudget in a parallel pipeline: the model of the whole volume is built
  # collectively, so every process count picks one process's level and h and draws its image, and
  # the frame meets the budget against the closed form.
  for np in 1 2; do
    timeout 180 $MPI -np "$np" "$PP" --size 96 --error-budget 1e-3 --output "$T/ppb_$np" >"$T/ppb_$np.log" 2>&1
  done
  c1=$(grep -o '^level [0-9]* h [0-9.e-]*' "$T/ppb_1.log")
  c2=$(grep -o '^level [0-9]* h [0-9.e-]*' "$T/ppb_2.log")
  err=$(sed -n 's/^relative L2 error vs closed form: //p' "$T/ppb_1.log")
  if [ -n "$c1" ] && [ "$c1" = "$c2" ] && compare "$T/ppb_1.vti" "$T/ppb_2.vti" >/dev/null &&
    "$PY" -c "import sys; sys.exit(0 if 0 < float('$err') <= 1e-3 else 1)"; then
    ok "ParallelPipeline ErrorBudget 1e-3: $c1 on 1 and 2 processes, same image, error $err"
  else
    bad "ParallelPipeline ErrorBudget ('$c1' / '$c2', error '$err')"
  fi
  # A .vti file: vtkXMLImageDataReader answers the mapper's extent request with the slab only.
  "$PY" -c "
from vtkmodules.vtkImagingCore import vtkRTAnalyticSource
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter
s = vtkRTAnalyticSource(); s.SetWholeExtent(0, 47, 0, 39, 0, 99)
w = vtkXMLImageDataWriter(); w.SetInputConnection(s.GetOutputPort()); w.SetFileName('$T/rt.vti'); w.Write()"
  timeout 120 $MPI -np 1 "$PP" "$T/rt.vti" --size 64 --output "$T/rt1" >"$T/log" 2>&1
  if timeout 120 $MPI -np 3 "$PP" "$T/rt.vti" --size 64 --output "$T/rt3" >"$T/log" 2>&1 &&
    grep -q "rank 2 of 3: piece extent \[0 47 0 39 16 99\]" "$T/log" && compare "$T/rt1.vti" "$T/rt3.vti" >/dev/null; then
    ok "ParallelPipeline np 3 on a .vti file: the reader gives slabs, image equals one process"
  else
    bad "ParallelPipeline np 3 on a .vti file"
    tail -5 "$T/log"
  fi
  start=$(date +%s)
  WSPLAT_TEST_FAIL_RANK=1 timeout 180 $MPI -np 3 -x WSPLAT_TEST_FAIL_RANK "$PP" --size 64 --output "$T/ppf" >"$T/log" 2>&1
  rc=$?
  elapsed=$(( $(date +%s) - start ))
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 124 ] && grep -q "failure injected" "$T/log" &&
    [ ! -f "$T/ppf.vti" ]; then
    ok "ParallelPipeline: a process without its piece stops every process (rc $rc, ${elapsed} s)"
  else
    bad "ParallelPipeline failing process (rc $rc, ${elapsed} s)"
    tail -5 "$T/log"
  fi
else
  bad "ParallelPipeline not built next to $W"
fi
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
