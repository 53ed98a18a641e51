#!/usr/bin/env bash
# capture_outputs.sh BUILD OUTDIR: render a fixed set of scenes with BUILD's wsplat and write the md5
# of every output to OUTDIR/hashes.txt. Run it over two builds and diff the hashes to show that a
# move-only change leaves every image byte-identical (issue 28; not part of the test suite).
# `wsplat view --snapshot` is left out: its interactive frame is timed, so it has two outcomes.
set -u
HERE=$(cd "$(dirname "$0")" && pwd)
B=$(cd "$1" && pwd)/bin; O=$2; rm -rf "$O"; mkdir -p "$O"; O=$(cd "$O" && pwd); cd "$O"
MNI=$HERE/../Data/mni152_t1_1mm.nii.gz
r() { name=$1; shift; $B/wsplat render "$@" --output $O/$name >/dev/null 2>$O/$name.err || echo "FAIL $name" >> $O/fails; }
r blobs0.vti phantom:blobs:64 --size 128
for L in 1 2 3; do r blobs$L.vti phantom:blobs:64 --size 128 --level $L; done
r auto.vti phantom:blobs:64 --size 128 --level auto
r auto_tight.vti phantom:ellipsoid:48 --size 96 --level auto --error-budget 0.002
r diag.vti phantom:ellipsoid:48 --size 100 --direction 0.3,-0.4,1 --up 0,0,1
r angles.vti phantom:noise:32 --size 80 --angles 0.4,1.1
r cone.vti phantom:blobs:48 --size 96 --camera-distance 150
r cone2.vti phantom:sparse:48 --size 96 --camera-distance 80 --view-angle 40 --level 1
r cone_table.vti phantom:blobs:32 --size 64 --camera-distance 100 --kernel table
r table.vti phantom:blobs:32 --size 64 --kernel table --direction 1,1,1
r full.vti phantom:blob:24 --size 48 --method full
r deg1.vti phantom:blobs:32 --size 64 --degree 1 --grid-degree 1
r deg5.vti phantom:blobs:32 --size 64 --degree 5 --grid-degree 5 --step 0.5
r gd0.vti phantom:blobs:32 --size 64 --grid-degree 0 --step 2
r skip.vti phantom:sparse:64 --size 128 --skip-below 1e-3
r skipf.vti phantom:sparse:64 --size 128 --skip-fraction 0.5 --level auto
r pix.vti phantom:blobs:32 --size 64 --pixel 0.5
r pix2.vti phantom:blobs:32 --size 64 --pixel 2 --direction 0,1,0 --up 0,0,1
r trans.mha phantom:ellipsoid:32 --size 64 --transmission --i0 10
r out.nii.gz phantom:ellipsoid:32 --size 64
r out.tif phantom:ellipsoid:32 --size 64
r out.png phantom:ellipsoid:32 --size 64 --invert
r out16.png phantom:ellipsoid:32 --size 64 --png-bits 16 --window 0,20
r mni0.vti $MNI --size 128 --direction 1,0,0 --up 0,0,1
r mni2.vti $MNI --size 128 --level 2 --camera-distance 400
r mnihu.vti $MNI --size 64 --level 3 --hu
cat > poses.json <<'P'
[{"direction":[0,0,1],"up":[0,1,0]},{"direction":[1,0,0],"up":[0,0,1],"camera_distance":200,"level":"auto"},{"direction":[0,1,1],"up":[0,0,1],"size":50,"level":2}]
P
r pose_%02d.vti phantom:blobs:40 --size 64 --poses poses.json
$B/wsplat demo --output $O/demo >/dev/null 2>&1 || echo "FAIL demo" >> fails
rm -f demo/table.* 
xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" $B/wsplat figure2 --output $O/figure2.png --alpha 0.3 --beta 0.7 >/dev/null 2>&1 || echo "FAIL figure2" >> fails
$B/wsplat table1 > table1.txt 2>&1 || echo "FAIL table1" >> fails
$B/wsplat pyramid phantom:blobs:32 --levels 3 --output $O/pyr >/dev/null 2>&1 || echo "FAIL pyramid" >> fails
# sparse VDB
if [ -x $B/MakeTestVDB ]; then $B/MakeTestVDB $O/cloud.vdb >/dev/null 2>&1 && {
  r vdb_dense.vti $O/cloud.vdb --size 96
  r vdb_sparse.vti $O/cloud.vdb --size 96 --sparse
  r vdb_sparse2.vti $O/cloud.vdb --size 96 --sparse --level 2
  mpirun --allow-run-as-root --oversubscribe -np 2 $B/wsplat render $O/cloud.vdb --size 96 --sparse --output $O/vdb_mpi.vti >/dev/null 2>&1 || echo "FAIL vdb_mpi" >> fails; }; fi
mpirun --allow-run-as-root --oversubscribe -np 2 $B/wsplat render phantom:blobs:48 --size 96 --level 1 --output $O/mpi.vti >/dev/null 2>&1 || echo "FAIL mpi" >> fails
find . -type f \( -name '*.vti' -o -name '*.png' -o -name '*.mha' -o -name '*.nii.gz' -o -name '*.tif' -o -name 'table1.txt' \) | sort | xargs md5sum > hashes.txt
wc -l < hashes.txt; cat fails 2>/dev/null
