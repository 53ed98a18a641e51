#!/bin/bash
# The backprojection of K views (issue 27): WaveletSplat's xray_adjoint_sum (one transpose of the
# level for the sum) against K xray_adjoint calls summed, and RTK's Joseph backprojector of the
# same K views in one filter; time and error against the closed form of the summed backprojection
# of a Gaussian image (bench/drr/adjoint_sum_common.py), parallel and cone beam.
#   bench/drr/adjoint_sum_bench.sh [N] [M] [K] [REPEATS]     (default 128 256 60 2)
# Python paths as bench/drr/adjoint_bench.sh (WSPLAT_PYTHONPATH, RTK_PYTHONPATH). Times: least of REPEATS.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
N=${1:-128}; M=${2:-256}; K=${3:-60}; R=${4:-2}
OUT=$(mktemp); trap 'rm -f "$OUT"' EXIT
PYTHONPATH=${WSPLAT_PYTHONPATH:-$HERE/../../build/python} /usr/bin/python3 "$HERE/adjoint_sum_ours.py" "$N" "$M" "$K" "$R" | grep '^{' >> "$OUT"
source "$HERE/peers.sh"
run_peer itk-rtk "${RTK_PYTHONPATH:-}" 'from itk import RTK' "$HERE/adjoint_sum_rtk.py" "$N" "$M" "$K" "$R"
/usr/bin/python3 - "$OUT" <<'PYEOF'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
print('| method | rays | volume | image | views | summed backprojection s | per view | K single adjoints s | speed-up | error vs closed form | sum vs loop |')
print('|---|---|---|---|---|---|---|---|---|---|---|')
for r in sorted(rows, key=lambda r: (r['cone'], r['method'])):
    loop = '%.3f' % r['loop_s'] if r['loop_s'] is not None else '-'
    speed = '%.1fx' % (r['loop_s'] / r['sum_s']) if r['loop_s'] is not None else '-'
    agree = '%.1e' % r['sum_vs_loop'] if r['sum_vs_loop'] is not None else '-'
    print('| %s | %s | %d^3 | %d^2 | %d | %.3f | %.4f | %s | %s | %.2e | %s |' % (
        r['method'], 'cone beam' if r['cone'] else 'parallel', r['n'], r['M'], r['K'], r['sum_s'], r['sum_s'] / r['K'],
        loop, speed, r['error'], agree))
PYEOF
