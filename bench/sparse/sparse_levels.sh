#!/bin/bash
# Sparse levels (issue 24): `wsplat render X.vdb --sparse --level J --json` for J = 0 .. 3 on
# MakeTestVDB fogs, under /usr/bin/time -v; prints a markdown table of the frame time (the least
# of REPEATS runs) with the automatic skip and with --skip-fraction 0, the speed-up against level
# 0, the bricks and coefficients of level J, the bricks' build time (time_s.pyramid: level 0 and
# the REDUCEs) and the process's peak resident memory.
#   bench/sparse/sparse_levels.sh build/bin/wsplat build/bin/MakeTestVDB [REPEATS] [SIGMA...]
#   (default 3 repeats; sigma 2.5 and 8 voxels; 40 blobs in a 512^3 box; a 512^2 screen)
set -euo pipefail
WSPLAT=$(realpath "$1"); MAKEVDB=$(realpath "$2"); shift 2
REPEATS=${1:-3}; shift || true
SIGMAS=${*:-2.5 8}
TMP=$(mktemp -d); trap 'rm -rf "$TMP"' EXIT
VIEW="--size 512 --direction 0.3,0.5,0.8"
echo "| fog | level | frame s | x cheaper | frame s, no skip | x cheaper | splats (no skip) | bricks | coefficients | bricks s | peak MiB |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for S in $SIGMAS; do
  "$MAKEVDB" "$TMP/fog.vdb" --blobs 40 --box 512 --sigma "$S" > /dev/null
  base=""; base0=""
  for L in 0 1 2 3; do
    best=""; best0=""; peak=0
    for r in $(seq "$REPEATS"); do
      /usr/bin/time -v "$WSPLAT" render "$TMP/fog.vdb" --sparse --level "$L" $VIEW --json --output "$TMP/o.vti" \
        > "$TMP/r.json" 2> "$TMP/t.txt"
      "$WSPLAT" render "$TMP/fog.vdb" --sparse --level "$L" $VIEW --skip-fraction 0 --json --output "$TMP/o.vti" \
        > "$TMP/r0.json"
      f=$(/usr/bin/python3 -c "import json;print(json.load(open('$TMP/r.json'))['time_s']['frame'])")
      f0=$(/usr/bin/python3 -c "import json;print(json.load(open('$TMP/r0.json'))['time_s']['frame'])")
      kb=$(awk '/Maximum resident/ {print $6}' "$TMP/t.txt")
      if [ -z "$best" ] || /usr/bin/python3 -c "import sys; sys.exit(0 if $f < $best else 1)"; then best=$f; fi
      if [ -z "$best0" ] || /usr/bin/python3 -c "import sys; sys.exit(0 if $f0 < $best0 else 1)"; then best0=$f0; fi
      [ "$kb" -gt "$peak" ] && peak=$kb
    done
    [ -z "$base" ] && base=$best && base0=$best0
    /usr/bin/python3 -c "
import json
d = json.load(open('$TMP/r.json')); d0 = json.load(open('$TMP/r0.json')); s = d['sparse']
print('| 40 blobs, sigma $S | %d | %.4f | %.1f | %.4f | %.1f | %d | %d | %d | %.2f | %.0f |' % ($L, $best, $base / $best,
  $best0, $base0 / $best0, d0['splats'], s['bricks'], s['coefficients'], d['time_s']['pyramid'], $peak / 1024))"
  done
done
