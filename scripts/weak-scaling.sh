#!/usr/bin/env bash
# The distributed swarm's weak-scaling table (issue 34 item 4, SPEC 6.4):
#   scripts/weak-scaling.sh [BUILD_DIR] [OUT_DIR]      (defaults: build, results/weak_scaling)
# runs `quadmr simulate --set model=swarm` under `mpirun -np P` for P = 1 and 2 with a
# fixed number of vehicles per rank (WEAK_SCALING_PER_RANK, default "100000 500000"),
# each integrator of WEAK_SCALING_METHODS (default "rk4 mr-fleet") on the batched path,
# WEAK_SCALING_STEPS steps of h = 0.01 (default 15), and the 1-rank run of the largest 2-rank
# N (the speed-up at fixed total N; at 5 x 10^5 per rank that is 10^6).  P = 1 runs the
# same distributed code without peers (QUADMR_DISTRIBUTED_SWARM=1).
#
# Every number comes from the run record quadmr writes on standard error (counted and
# timed by the code, distributed/distributed_swarm.h's DistributedStats), nothing is
# estimated: steps, the integrator's wall time (max over ranks), the compute CPU time of
# the integrating thread outside the halo exchange (max over ranks), the halo exchange's
# wall time, the exchanges, the halo's bytes per exchange (sent, summed over the ranks),
# the set-up (max over ranks) and each rank's peak resident set (getrusage, max and min).
# A run quadmr refuses (mr-fleet does not run distributed yet) is a row with status
# "refused" and its one-line reason.
#
# Writes OUT_DIR/weak_scaling.csv (one row per run), OUT_DIR/speedup.csv (1 vs 2 ranks at
# each 2-rank N) and OUT_DIR/meta.json (machine, load, commit, settings).  On a shared
# machine wall times are the scheduler's: read the CPU columns and the load in meta.json.
set -euo pipefail
source_dir=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$source_dir/build}" && pwd)
out=${2:-$source_dir/results/weak_scaling}
per_rank=${WEAK_SCALING_PER_RANK:-100000 500000}
methods=${WEAK_SCALING_METHODS:-rk4 mr-fleet}
steps=${WEAK_SCALING_STEPS:-15}
h=0.01
mkdir -p "$out"
log=$(mktemp)
trap 'rm -f "$log" "$log.csv"' EXIT

span=$(awk -v s="$steps" -v h="$h" 'BEGIN { printf "%.10g", s * h }')
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
csv="$out/weak_scaling.csv"
echo "method,ranks,N,N_per_rank,status,reason,steps,wall_s,cpu_compute_s,exchange_wall_s,exchanges,wall_us_per_vehicle_step,cpu_us_per_rank_vehicle_step,setup_s,peak_rss_mb_max,peak_rss_mb_min,halo_bytes_per_exchange,halo_bytes_per_step,load1" > "$csv"

# One run: method, ranks, N.  Appends a row to the CSV.
run() {
  local method=$1 np=$2 N=$3 status=ok reason="" rc=0
  local args=(--set model=swarm --set "params.N=$N" --set "integrator.name=$method"
              --set "t_final=$span" --set "output_dt=$span")
  # rk4 on the batched path at h; mr-fleet is batched only (no path key) and adaptive.
  case "$method" in
    rk4) args+=(--set integrator.path=batched --set "integrator.h=$h") ;;
  esac
  QUADMR_DISTRIBUTED_SWARM=1 timeout 900 mpirun --allow-run-as-root --oversubscribe -np "$np" \
    -x QUADMR_DISTRIBUTED_SWARM "$build/quadmr" simulate "${args[@]}" --out "$log.csv" \
    > /dev/null 2> "$log" || rc=$?
  local load1
  load1=$(cut -d' ' -f1 /proc/loadavg)
  if [ "$rc" -ne 0 ]; then
    status=$([ "$rc" -eq 2 ] && echo refused || echo failed)
    # quadmr's own line (mpirun's notes follow it).
    reason=$(grep -m1 '^quadmr' "$log" | sed 's/^quadmr[^:]*: //; s/"/'"'"'/g; s/,/;/g' || true)
    echo "$method,$np,$N,$((N / np)),$status,\"$reason\",,,,,,,,,,,,,$load1" >> "$csv"
    echo "weak-scaling: $method on $np rank(s), N = $N: $status ($reason)" >&2
    return
  fi
  # The two record lines of cli/main.cc (RunDistributed).
  awk -v method="$method" -v np="$np" -v N="$N" -v load1="$load1" '
    function after(line, key,   i) { i = index(line, key); return i ? substr(line, i + length(key)) + 0 : "" }
    /rhs evals/ {
      steps = after($0, "steps ")
      ms = $0; sub(/^.*\(per rank\), /, "", ms); wall = ms + 0
      ex = $0; sub(/^.*halo exchange /, "", ex); exch = ex + 0
      ne = $0; sub(/^.*min over ranks, /, "", ne); exchanges = ne + 0
      cpu = after($0, "compute CPU ")
    }
    /block states per rank/ {
      setup = after($0, "set-up ")
      rss_max = after($0, "peak memory ")
      mn = $0; sub(/^.*MB max \/ /, "", mn); rss_min = mn + 0
      bytes = after($0, "halo ")
    }
    END {
      if (steps == "" || setup == "") { print "weak-scaling: no run record" > "/dev/stderr"; exit 1 }
      vs = steps * N
      printf "%s,%d,%d,%d,ok,,%d,%.6f,%.6f,%.6f,%d,%.6f,%.6f,%.3f,%.1f,%.1f,%d,%.1f,%s\n",
        method, np, N, N / np, steps, wall / 1e3, cpu / 1e3, exch / 1e3, exchanges,
        1e6 * wall / 1e3 / vs, 1e6 * cpu / 1e3 / (vs / np), setup, rss_max, rss_min, bytes,
        bytes * exchanges / steps, load1
    }' "$log" >> "$csv" || { cat "$log" >&2; exit 1; }
  echo "weak-scaling: $method on $np rank(s), N = $N: $(tail -1 "$csv")" >&2
}

largest=0
for method in $methods; do
  for n in $per_rank; do
    run "$method" 1 "$n"
    run "$method" 2 $((2 * n))
    [ $((2 * n)) -gt "$largest" ] && largest=$((2 * n))
  done
  # Fixed total N: the largest 2-rank N on one rank (unless a per-rank size already was it).
  case " $per_rank " in *" $largest "*) ;; *) run "$method" 1 "$largest" ;; esac
done

# The 2-rank speed-up at each N run on both 1 and 2 ranks: wall (the job's time) and the
# CPU critical path (one rank's compute against the busiest of two).
awk -F, 'NR == 1 { next }
  $5 == "ok" { key = $1 "," $3; wall[key, $2] = $8; cpu[key, $2] = $9; keys[key] = 1 }
  END {
    print "method,N,wall_1_rank_s,wall_2_ranks_s,speedup_wall,cpu_1_rank_s,cpu_2_ranks_max_s,speedup_cpu_critical_path"
    for (k in keys) if ((k, 1) in wall && (k, 2) in wall)
      printf "%s,%.6f,%.6f,%.3f,%.6f,%.6f,%.3f\n", k, wall[k, 1], wall[k, 2], wall[k, 1] / wall[k, 2],
        cpu[k, 1], cpu[k, 2], cpu[k, 1] / cpu[k, 2]
  }' "$csv" > "$out/speedup.csv"

commit=$(git -C "$source_dir" rev-parse --short HEAD 2> /dev/null || echo unknown)
cat > "$out/meta.json" << JSON
{
  "study": "weak_scaling",
  "command": "scripts/weak-scaling.sh",
  "commit": "$commit",
  "date_utc": "$(date -u +%Y-%m-%dT%H:%M:%SZ)",
  "host_cores": $(nproc),
  "load_average_before": "$load_before",
  "load_average_after": "$(cut -d' ' -f1-3 /proc/loadavg)",
  "mpirun": "$(mpirun --version 2> /dev/null | head -1)",
  "vehicles_per_rank": "$per_rank",
  "methods": "$methods",
  "steps": $steps,
  "h": $h,
  "integrator_path": "batched",
  "notes": "wall_s: the integrator's wall time, max over ranks; cpu_compute_s: the integrating thread's CPU time outside the halo exchange, max over ranks; cpu_us_per_rank_vehicle_step = cpu_compute_s / (steps N / ranks); wall_us_per_vehicle_step = wall_s / (steps N); setup_s: max over ranks, from the start of the run to the first step; peak_rss_mb: each rank's peak resident set (getrusage), max and min over ranks; halo_bytes_per_exchange: sent, summed over the ranks (positions only, MPI envelopes not counted), halo_bytes_per_step = that x exchanges / steps. On a machine shared with other jobs the wall times are the scheduler's; the CPU times and the load average say what the ranks computed."
}
JSON
echo "weak-scaling: wrote $csv, $out/speedup.csv, $out/meta.json" >&2
