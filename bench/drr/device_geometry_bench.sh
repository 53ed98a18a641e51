#!/usr/bin/env bash
# device_geometry_bench.sh [OLD_BUILD] [NEW_BUILD]: the frame time (time_s.frame, the least of REPEATS (8),
# interleaved) of one cone beam of the MNI template given three ways that make the same rays:
# today's --camera-distance/--view-angle, the detector of --source-to-detector with its --pixel,
# and the JSON's --projection-matrix; and, with OLD_BUILD, today's options on the build before
# issue 39. Then a 320 x 200 detector of rectangular pixels with its principal point off the
# centre against the 320 x 320 square-pixel detector it is cut from. Prints a Markdown table.
set -u
HERE=$(cd "$(dirname "$0")" && pwd)
OLD=${1:-}; NEW=${2:-$HERE/../../build}/bin/wsplat
MNI=$HERE/../../Testing/Data/mni152_t1_1mm.nii.gz
T=${TMPDIR:-/tmp}
VIEW="--direction 0.3,0.5,0.8 --up 0,0,1 --size 512"
ft() { local w=$1; shift; "$w" render "$MNI" "$@" --json --output "$T/device_bench.vti" 2>/dev/null |
  python3 -c "import json,sys; print(json.load(sys.stdin)['time_s']['frame'])"; }
read -r P PIX < <("$NEW" render "$MNI" $VIEW --camera-distance 400 --json --output "$T/device_bench.vti" |
  python3 -c "import json,sys; g=json.load(sys.stdin)['geometry']; print(','.join('%.17g' % v for v in g['projection_matrix']), g['pixel'])")
DU=$(python3 -c "print(1.5 * $PIX)")
declare -a NAMES ARGS BIN
add() { NAMES+=("$1"); BIN+=("$2"); shift 2; ARGS+=("$*"); }
add "--camera-distance 400 (today's options)" "$NEW" $VIEW --camera-distance 400
add "--camera-distance 400 --source-to-detector 600 --pixel $DU" "$NEW" $VIEW --camera-distance 400 --source-to-detector 600 --pixel $DU
add "--projection-matrix (the same rays)" "$NEW" --size 512 --projection-matrix $P
[ -n "$OLD" ] && add "--camera-distance 400, build before issue 39" "$OLD/bin/wsplat" $VIEW --camera-distance 400
add "320 x 320 square pixels 0.6" "$NEW" --direction 0.3,0.5,0.8 --up 0,0,1 --size 320 --camera-distance 400 --source-to-detector 600 --pixel 0.6
add "320 x 200, pixels 0.6 x 0.96, principal point 200,60" "$NEW" --direction 0.3,0.5,0.8 --up 0,0,1 --size 320,200 --camera-distance 400 --source-to-detector 600 --pixel 0.6,0.96 --principal-point 200,60
declare -a BEST
for k in "${!NAMES[@]}"; do BEST[$k]=9; done
for r in $(seq 1 ${REPEATS:-8}); do
  for k in "${!NAMES[@]}"; do
    t=$(ft "${BIN[$k]}" ${ARGS[$k]}); BEST[$k]=$(python3 -c "print(min(${BEST[$k]}, $t))")
  done
done
echo "| MNI 193 x 229 x 193, cone beam at 400 mm, level 0 | frame s |"
echo "|---|---|"
for k in "${!NAMES[@]}"; do printf '| %s | %.4f |\n' "${NAMES[$k]}" "${BEST[$k]}"; done
