#!/bin/bash
# Pyramid time and peak memory against volume size (issue 24): for each N, `wsplat render
# phantom:noise:N --json` under /usr/bin/time -v; prints a markdown table of time_s.pyramid (the
# least of REPEATS runs), ns per voxel, the process's peak resident memory and bytes per voxel.
#   bench/pyramid/pyramid_table.sh build/bin/wsplat [REPEATS] [N...]   (default 2; 64 .. 768)
set -euo pipefail
WSPLAT=$(realpath "$1"); shift
REPEATS=${1:-2}; shift || true
SIZES=${*:-64 128 256 384 512 768}
TMP=$(mktemp -d); trap 'rm -rf "$TMP"' EXIT
echo "| size | pyramid s | ns per voxel | peak MiB | peak bytes per voxel | total s |"
echo "|---|---|---|---|---|---|"
for N in $SIZES; do
  best=""; peak=0; total=""
  for r in $(seq "$REPEATS"); do
    /usr/bin/time -v "$WSPLAT" render "phantom:noise:$N" --json --size 256 --output "$TMP/o.vti" \
      > "$TMP/r.json" 2> "$TMP/t.txt"
    p=$(/usr/bin/python3 -c "import json;print(json.load(open('$TMP/r.json'))['time_s']['pyramid'])")
    t=$(/usr/bin/python3 -c "import json;print(json.load(open('$TMP/r.json'))['time_s']['total'])")
    kb=$(awk '/Maximum resident/ {print $6}' "$TMP/t.txt")
    if [ -z "$best" ] || /usr/bin/python3 -c "import sys; sys.exit(0 if $p < $best else 1)"; then best=$p; total=$t; fi
    [ "$kb" -gt "$peak" ] && peak=$kb
  done
  /usr/bin/python3 -c "
n=$N**3; p=$best; kb=$peak
print('| %d^3 | %.2f | %.0f | %.0f | %.1f | %.1f |' % ($N, p, p / n * 1e9, kb / 1024, kb * 1024 / n, $total))"
done
