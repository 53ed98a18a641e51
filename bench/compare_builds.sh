#!/usr/bin/env bash
# compare_builds.sh OLD_BUILD NEW_BUILD: the frame time (time_s.frame of `wsplat render --json`: view
# set-up, splat, filters; the least of 6) of two builds on the same scenes, interleaved render by
# render (old, new, new, old, ...) so that the machine's drift cancels. Prints a Markdown table.
set -u
HERE=$(cd "$(dirname "$0")" && pwd)
MNI=$HERE/../Testing/Data/mni152_t1_1mm.nii.gz
OLD=$1/bin/wsplat; NEW=$2/bin/wsplat
echo "| scene | old s | new s | change |"
echo "|---|---|---|---|"
ft() { "$1" render $2 --json --output "${TMPDIR:-/tmp}/compare_builds.vti" 2>/dev/null | python3 -c "import json,sys; print(json.load(sys.stdin)['time_s']['frame'])"; }
while IFS= read -r sc; do
  o=9; n=9
  for r in 1 2 3; do
    a=$(ft $OLD "$sc"); b=$(ft $NEW "$sc"); c=$(ft $NEW "$sc"); d=$(ft $OLD "$sc")
    o=$(python3 -c "print(min($o,$a,$d))"); n=$(python3 -c "print(min($n,$b,$c))")
  done
  printf '| %s | %.4f | %.4f | %+.1f %% |\n' "${sc/$MNI/MNI}" $o $n $(python3 -c "print(100*($n/$o-1))")
done <<SC
phantom:blobs:128 --size 512
phantom:blobs:128 --size 512 --camera-distance 300
phantom:blobs:128 --size 512 --level 2
phantom:sparse:128 --size 512 --level auto
phantom:blobs:64 --size 256 --kernel table
$MNI --size 512 --direction 1,0,0 --up 0,0,1
$MNI --size 512 --direction 0.3,0.5,0.8 --up 0,0,1
$MNI --size 512 --camera-distance 400
SC
