#!/usr/bin/env bash
# Weak scaling of the distributed swarm (SPEC 6.4, bench/README "Distributed swarm"):
# N = PER_RANK vehicles per rank on 1 and 2 ranks, rk4 (h = 0.001) and cvode + gmres
# (rtol = atol = 1e-12), t in [0, T]; each configuration REPEATS times, one line per run:
#   method mode ranks N wall_ms exchange_max_ms exchange_min_ms exchanges steps rhs_evals
#   compute_cpu_ms (the integrating thread's CPU time outside the exchange, max over ranks)
# mode: serial (no mpirun, the serial swarm), dist (the distributed code; on 1 rank
# with QUADMR_DISTRIBUTED_SWARM=1, so the same code without peers).  Then the halo's
# latency alone: N = 8 on 2 ranks, where the compute between exchanges is tiny.
#   bench/swarm_weak_scaling.sh BUILD_DIR [PER_RANK=5000] [T=0.2] [REPEATS=3]
set -euo pipefail
quadmr=$(cd "$1" && pwd)/quadmr
per_rank=${2:-5000}
t_final=${3:-0.2}
repeats=${4:-3}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
mpirun=(mpirun --allow-run-as-root --oversubscribe)

# The figures of simulate's closing line (serial: the wall time only).
parse() {
  sed -n 's/.*steps \([0-9]*\), rhs evals \([0-9]*\) (per rank), \([0-9.]*\) ms; halo exchange \([0-9.]*\) ms max \/ \([0-9.]*\) ms min over ranks, \([0-9]*\) exchanges.*compute CPU \([0-9.]*\) ms.*/\3 \4 \5 \6 \1 \2 \7/p;
          s/.*steps slow\/fast \([0-9]*\)\/[0-9]*, .*, \([0-9.]*\) ms$/\2 - - - \1 -/p' "$1"
}

run() {  # method mode ranks N extra...
  local method=$1 mode=$2 ranks=$3 n=$4
  shift 4
  local args=(simulate --set model=swarm --set params.N="$n" --set t_final="$t_final"
              --set output_dt="$t_final" --set integrator.name="$method" "$@" --out "$out/x.csv")
  case "$mode" in
    serial) "$quadmr" "${args[@]}" 2> "$out/log" ;;
    dist) QUADMR_DISTRIBUTED_SWARM=1 "${mpirun[@]}" -x QUADMR_DISTRIBUTED_SWARM -np "$ranks" \
            "$quadmr" "${args[@]}" 2> "$out/log" ;;
  esac
  echo "$method $mode $ranks $n $(parse "$out/log")"
}

echo "# $(date -u +%FT%TZ) $(nproc) cores; uptime before: $(uptime)"
echo "# method mode ranks N wall_ms exchange_max_ms exchange_min_ms exchanges steps rhs_evals compute_cpu_ms"
for ((r = 0; r < repeats; ++r)); do
  run rk4 serial 1 "$per_rank"
  run rk4 dist 1 "$per_rank"
  run rk4 dist 2 $((2 * per_rank))
  run cvode serial 1 "$per_rank" --set integrator.linear_solver=gmres
  run cvode dist 1 "$per_rank" --set integrator.linear_solver=gmres
  run cvode dist 2 $((2 * per_rank)) --set integrator.linear_solver=gmres
done
t_final=1.0
for ((r = 0; r < repeats; ++r)); do run rk4 dist 2 8; done
echo "# uptime after: $(uptime)"
