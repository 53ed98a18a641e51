#!/usr/bin/env bash
# The CLI's volume input under ASan+UBSan (FuzzReaders.cxx): valid seeds of every format, written
# with VTK's own writers (make_medical.py), the DICOM writer (make_dicom.py) and MakeTestVDB, then
# mutated and truncated copies read in one process.
# Usage: fuzz_readers.sh FUZZREADERS [MAKETESTVDB|none] [CASES]
set -euo pipefail
FUZZ="$1"; VDB="${2:-none}"; CASES="${3:-60}"
HERE="$(cd "$(dirname "$0")" && pwd)"
T="$(mktemp -d)"; trap 'rm -rf "$T"' EXIT
S="$T/seeds"; mkdir -p "$S" "$T/medical"
/usr/bin/python3 "$HERE/make_medical.py" "$T/medical" > /dev/null
cp "$T/medical/ct.nii.gz" "$T/medical/vol.nrrd" "$T/medical/vol.vti" "$S/"
/usr/bin/python3 - "$T/medical/vol.vti" "$S" <<'PY'
import sys
from vtkmodules.vtkIOXML import vtkXMLImageDataReader
from vtkmodules.vtkIOImage import vtkMetaImageWriter, vtkNIFTIImageWriter
r = vtkXMLImageDataReader(); r.SetFileName(sys.argv[1]); r.Update()
d = sys.argv[2]
w = vtkMetaImageWriter(); w.SetFileName(d + "/vol.mha"); w.SetInputData(r.GetOutput()); w.SetCompression(False); w.Write()
w = vtkMetaImageWriter(); w.SetFileName(d + "/vol.mhd"); w.SetRAWFileName(d + "/vol.raw"); w.SetInputData(r.GetOutput()); w.SetCompression(False); w.Write()
w = vtkNIFTIImageWriter(); w.SetFileName(d + "/vol.nii"); w.SetInputData(r.GetOutput()); w.Write()
PY
mkdir -p "$S/series"
/usr/bin/python3 "$HERE/make_dicom.py" "$S/series" > /dev/null
if [ "$VDB" != none ]; then
  "$VDB" "$S/fog.vdb" --blobs 2 --box 32 > /dev/null
fi
exec "$FUZZ" "$S" --cases "$CASES"
