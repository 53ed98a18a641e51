# Sourced by the DRR benchmarks (adjoint_bench.sh, adjoint_sum_bench.sh).
# run_peer NAME PYTHONPATH PROBE SCRIPT ARGS...: the JSON rows of a peer's SCRIPT appended to $OUT
# when PROBE (Python code) imports its packages from PYTHONPATH; otherwise a note on stderr.
run_peer() {
  local name=$1 path=$2 probe=$3
  shift 3
  if PYTHONPATH=$path python3 -c "$probe" 2>/dev/null; then
    PYTHONPATH=$path python3 "$@" | grep '^{' >> "$OUT"
  else
    echo "($name not found: its rows are left out)" >&2
  fi
}
