#!/bin/bash
# The X-ray's adjoint against RTK's Joseph backprojector and DiffDRR's autograd (issue 27): time and error against the
# closed form of a Gaussian image's backprojection (bench/drr/adjoint_common.py), parallel and
# cone beam, and the forward X-ray of each beside it.
#   bench/drr/adjoint_bench.sh [N] [M] [REPEATS]      (default 128 256 3: a 128^3 volume, 256^2 image)
# WaveletSplat runs on Debian's /usr/bin/python3 with PYTHONPATH=build/python (or WSPLAT_PYTHONPATH).
# RTK (PyPI's itk-rtk) runs on `python3` with RTK_PYTHONPATH, e.g.
#   python3 -m pip install --target /tmp/rtk itk-rtk && RTK_PYTHONPATH=/tmp/rtk bench/drr/adjoint_bench.sh
# DiffDRR (PyPI's diffdrr with PyTorch, run on the CPU) likewise with DIFFDRR_PYTHONPATH. Without
# itk-rtk or diffdrr their rows are left out. Times are the least of REPEATS runs.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
N=${1:-128}; M=${2:-256}; R=${3:-3}
OUT=$(mktemp); trap 'rm -f "$OUT"' EXIT
PYTHONPATH=${WSPLAT_PYTHONPATH:-$HERE/../../build/python} /usr/bin/python3 "$HERE/adjoint_ours.py" "$N" "$M" "$R" | grep '^{' >> "$OUT"
source "$HERE/peers.sh"
run_peer itk-rtk "${RTK_PYTHONPATH:-}" 'from itk import RTK' "$HERE/adjoint_rtk.py" "$N" "$M" "$R"
run_peer diffdrr "${DIFFDRR_PYTHONPATH:-}" 'import diffdrr, torch' "$HERE/adjoint_diffdrr.py" "$N" "$M" "$R"
/usr/bin/python3 - "$OUT" <<'PYEOF'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
print('| method | rays | volume | image | forward s | adjoint s | adjoint / forward | error vs closed form | with best scale (scale) |')
print('|---|---|---|---|---|---|---|---|---|')
for r in sorted(rows, key=lambda r: (r['cone'], r['method'])):
    print('| %s | %s | %d^3 | %d^2 | %.3f | %.3f | %.2f | %.2e | %.2e (%.4f) |' % (
        r['method'], 'cone beam' if r['cone'] else 'parallel', r['n'], r['M'], r['forward_s'], r['adjoint_s'],
        r['adjoint_s'] / r['forward_s'], r['error'], r['error_scaled'], r['scale']))
PYEOF
