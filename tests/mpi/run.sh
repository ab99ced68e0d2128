#!/usr/bin/env bash
# A study split over MPI ranks (SPEC 6.4), as ctest runs it: tests/mpi/run.sh BUILD_DIR CASE
#   same-files   `study control --quick` under mpirun -np 2 writes the same files as
#                the serial run (report/compare_results.py: all but timing and
#                provenance), and meta.json records mpi_ranks = 2
#   rank-fails   a run that throws on rank 1 (QUADMR_FAIL_CONTROL_RUN=1) ends the whole
#                job with exit 1 and the run named, within a timeout: no hang
#   study-NAME   `study NAME --quick` (work-precision, stability, crossover, scale, and
#                the robustness seeds of table2 and speedup) split over 2 ranks writes
#                the serial run's files (compare_results: 0 differences); stability
#                also over 3 ranks (an uneven split, the same order)
#   split-fails  a work-precision point that throws on rank 1 fails the study as serially,
#                the run named, within a timeout
#   swarm        the distributed swarm equals the serial one (swarm_distributed below)
#   swarm-block  each rank holds only its block; batched rk4 on it equals the serial
#                batched run (swarm_block below)
#   weak-scaling scripts/weak-scaling.sh's table on a tiny swarm (weak_scaling below)
set -euo pipefail
build=$(cd "$1" && pwd)
case_name=$2
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# Root in CI and containers needs --allow-run-as-root; 2 ranks on any machine.
mpirun=(mpirun --allow-run-as-root --oversubscribe -np 2)

# `study NAME --quick` serially and over NP ranks: the same files but for timing.
same_study() {
  local name=$1 np=$2
  timeout 600 "$build/quadmr" study "$name" --quick --out "$out/serial" 2> "$out/serial.log" \
    || { cat "$out/serial.log"; exit 1; }
  timeout 600 mpirun --allow-run-as-root --oversubscribe -np "$np" "$build/quadmr" study "$name" \
    --quick --out "$out/mpi$np" 2> "$out/mpi.log" || { cat "$out/mpi.log"; exit 1; }
  /usr/bin/python3 "$source_dir/report/compare_results.py" "$out/serial/$name" "$out/mpi$np/$name"
  grep -q "\"mpi_ranks\": $np" "$out/mpi$np/$name/meta.json"
  echo "mpi study-$name over $np ranks: ok"
}

# A study whose run 1 throws on rank 1 (the test hook QUADMR_FAIL_<STUDY>_RUN=1) fails
# as serially: exit 1 within the timeout, the run and rank named, meta.json "failed".
study_fails() {
  local case=$1 study=$2 hook=$3 status=0
  env "$hook=1" timeout 300 "${mpirun[@]}" -x "$hook" \
    "$build/quadmr" study "$study" --quick --out "$out/mpi" > "$out/log" 2>&1 || status=$?
  cat "$out/log"
  [ "$status" -ne 124 ] || { echo "mpi $case: hung (timeout)"; exit 1; }
  [ "$status" -eq 1 ] || { echo "mpi $case: exit $status, expected 1"; exit 1; }
  grep -q "$study run 1 (on rank 1): injected failure" "$out/log"
  grep -q '"status": "failed"' "$out/mpi/$study/meta.json"
  echo "mpi $case: ok"
}

# The distributed swarm (SPEC 6.4): `simulate --set model=swarm` serial and under
# mpirun -np 2, for rk4, arkode-erk and cvode + gmres at N = 8 (every state) and N = 37
# (uneven blocks 18 / 19; the summary, reduced over the ranks), K = 2 and 4, the CSVs
# compared by report/compare_results.py within
#   rk4            --rtol 1e-12 (SPEC 6.4's fixed-step bound; the states agree to the
#                  bit, the centroid's sum runs in another order: --atol 1e-14)
#   arkode-erk     its default rtol 1e-6, atol 1e-10: --rtol 1e-4 --atol 1e-6 (an
#                  accept/reject decision the global norm's order flips moves the
#                  trajectory by about the global error; measured 4e-6 relative)
#   cvode + gmres  its default rtol = atol = 1e-12: --rtol 1e-9 --atol 1e-11
# the same on 3 and 4 ranks (swarm_more_ranks); then a failure on rank 1 only (rk4, h = 0.25: vehicle 5 leaves the admissible
# attitude at t = 0.5) ends the job with exit 1 and the serial rows, within a timeout;
# and the refusals (exit 2, one line naming the valid choices).
swarm_distributed() {
  local n k name extra tol common
  for n in 8 37; do
    for k in 2 4; do
      # (fd 3: mpirun reads standard input)
      while IFS='|' read -r -u 3 name extra tol; do
        # shellcheck disable=SC2206  # $extra: zero or more words, split on purpose
        common=(simulate --set model=swarm --set "params.N=$n" --set "params.K=$k" --set t_final=2
                --set output_dt=0.1 --set "integrator.name=$name" $extra)
        rm -rf "$out/s" "$out/p" && mkdir -p "$out/s" "$out/p"
        timeout 120 "$build/quadmr" "${common[@]}" --out "$out/s/swarm.csv" 2> "$out/s.log" ||
          { cat "$out/s.log"; exit 1; }
        timeout 120 "${mpirun[@]}" "$build/quadmr" "${common[@]}" --out "$out/p/swarm.csv" \
          2> "$out/p.log" || { cat "$out/p.log"; exit 1; }
        grep -q "on 2 MPI ranks" "$out/p.log" || { cat "$out/p.log"; exit 1; }
        # shellcheck disable=SC2086
        /usr/bin/python3 "$source_dir/report/compare_results.py" "$out/s" "$out/p" $tol ||
          { echo "mpi swarm: N=$n K=$k $name $extra differs"; exit 1; }
      done 3<<'RUNS'
rk4||--rtol 1e-12 --atol 1e-14
arkode-erk||--rtol 1e-4 --atol 1e-6
cvode|--set integrator.linear_solver=gmres|--rtol 1e-9 --atol 1e-11
RUNS
    done
  done
  swarm_rotors
  swarm_more_ranks
  swarm_fails_and_refusals
  echo "mpi swarm: ok"
}

# The 16-state vehicle (params.vehicle = rotors, SPEC 1.6): serial and np 2 at N = 8,
# K = 2 and 4; rk4 runs the serial swarm's arithmetic, so the CSVs are equal byte for
# byte (cmp); cvode + gmres (16 x 16 block-Jacobi blocks) within the tolerance above.
swarm_rotors() {
  local k name extra tol common
  for k in 2 4; do
    while IFS='|' read -r -u 3 name extra tol; do
      # shellcheck disable=SC2206  # $extra: zero or more words, split on purpose
      common=(simulate --set model=swarm --set params.vehicle=rotors --set params.N=8
              --set "params.K=$k" --set t_final=2 --set output_dt=0.1 --set "integrator.name=$name"
              $extra)
      rm -rf "$out/s" "$out/p" && mkdir -p "$out/s" "$out/p"
      timeout 120 "$build/quadmr" "${common[@]}" --out "$out/s/swarm.csv" 2> "$out/s.log" ||
        { cat "$out/s.log"; exit 1; }
      timeout 120 "${mpirun[@]}" "$build/quadmr" "${common[@]}" --out "$out/p/swarm.csv" \
        2> "$out/p.log" < /dev/null || { cat "$out/p.log"; exit 1; }
      grep -q "on 2 MPI ranks" "$out/p.log" || { cat "$out/p.log"; exit 1; }
      head -1 "$out/p/swarm.csv" | grep -q ',w4.7$' ||
        { echo "mpi swarm: rotors K=$k $name: the header lacks w4.7"; exit 1; }
      if [ "$name" = rk4 ]; then
        cmp "$out/s/swarm.csv" "$out/p/swarm.csv" ||
          { echo "mpi swarm: rotors K=$k rk4 is not bit-identical to the serial run"; exit 1; }
      else
        # shellcheck disable=SC2086
        /usr/bin/python3 "$source_dir/report/compare_results.py" "$out/s" "$out/p" $tol ||
          { echo "mpi swarm: rotors K=$k $name $extra differs"; exit 1; }
      fi
    done 3<<'RUNS'
rk4||
cvode|--set integrator.linear_solver=gmres|--rtol 1e-9 --atol 1e-11
RUNS
  done
}

# With 2 ranks both ends of a block face the same peer: 3 ranks give each rank two
# peers, and N = 5, K = 8 on 4 ranks a neighbourhood that reaches past the next rank.
swarm_more_ranks() {
  local np n k run
  for run in "3 37 4" "4 5 8"; do
    read -r np n k <<< "$run"
    local common=(simulate --set model=swarm --set "params.N=$n" --set "params.K=$k" --set t_final=1
                  --set output_dt=0.1 --output states)
    rm -rf "$out/s" "$out/p" && mkdir -p "$out/s" "$out/p"
    "$build/quadmr" "${common[@]}" --out "$out/s/swarm.csv" 2> "$out/s.log" || { cat "$out/s.log"; exit 1; }
    timeout 120 mpirun --allow-run-as-root --oversubscribe -np "$np" "$build/quadmr" "${common[@]}" \
      --out "$out/p/swarm.csv" 2> "$out/p.log" < /dev/null || { cat "$out/p.log"; exit 1; }
    /usr/bin/python3 "$source_dir/report/compare_results.py" "$out/s" "$out/p" --rtol 1e-12 ||
      { echo "mpi swarm: N=$n K=$k on $np ranks differs"; exit 1; }
  done
}

swarm_fails_and_refusals() {
  local common=(simulate --set model=swarm --set params.N=8 --set t_final=5 --set output_dt=0.25
                --set integrator.h=0.25)
  local status=0
  rm -rf "$out/s" "$out/p" && mkdir -p "$out/s" "$out/p"
  "$build/quadmr" "${common[@]}" --out "$out/s/swarm.csv" 2> /dev/null || true
  timeout 120 "${mpirun[@]}" "$build/quadmr" "${common[@]}" --out "$out/p/swarm.csv" \
    > "$out/p.log" 2>&1 || status=$?
  [ "$status" -ne 124 ] || { echo "mpi swarm: a failure on one rank hung (timeout)"; exit 1; }
  [ "$status" -ne 0 ] || { cat "$out/p.log"; echo "mpi swarm: exit 0 despite the failure"; exit 1; }
  grep -q "failed at t = 0.5: vehicle 5: singular attitude" "$out/p.log" || { cat "$out/p.log"; exit 1; }
  /usr/bin/python3 "$source_dir/report/compare_results.py" "$out/s" "$out/p" --rtol 1e-12
  local refused
  for refused in "integrator.name=euler|valid: arkode-erk, cvode, rk4" \
                 "integrator.name=cvode|integrator.linear_solver: 'dense' does not run distributed"; do
    status=0
    timeout 120 "${mpirun[@]}" "$build/quadmr" simulate --set model=swarm --set "${refused%%|*}" \
      --out "$out/p/x.csv" > "$out/p.log" 2>&1 || status=$?
    if [ "$status" -ne 2 ] || ! grep -q "${refused#*|}" "$out/p.log"; then
      cat "$out/p.log"
      exit 1
    fi
  done
}

# A signal under mpirun (issue 26): SIGTERM to mpirun (OpenMPI forwards SIGTERM to every
# rank; SIGINT to mpirun arrives as SIGTERM too), to rank 1 alone and to rank 0 alone:
# each time the study in progress ends "interrupted", written by rank 0, every rank has
# ended, within a timeout, and a rerun first removes the old meta.json.  (SIGTERM to
# mpirun once failed 1 in 10 under load: mpirun's second before SIGKILL ends at the first
# rank's exit, and rank 1 ended before rank 0 had written; parallel/ranks.h.)
# The state of process $1 (/proc/PID/stat) unless it has ended (gone, or a zombie).
runs() {
  local state
  state=$(awk '{print $3}' "/proc/$1/stat" 2> /dev/null) || true
  [ -z "$state" ] || [ "$state" = Z ] || echo "$state"
}

signal_ends_every_rank() {
  local target
  for target in mpirun rank1 rank0; do
    rm -rf "$out/sig" "$out/sig.log"
    timeout 120 "${mpirun[@]}" "$build/quadmr" study stability --out "$out/sig" \
      2> "$out/sig.log" &
    local runner=$!
    # The study is in progress (its meta.json removed, the interrupt armed) once rank 0
    # has said "start"; the full study runs for about 10 s, the signal comes at once.
    local waited=0
    until grep -q '^\[stability\] start' "$out/sig.log" 2> /dev/null || [ $waited -ge 600 ]; do
      sleep 0.1
      waited=$((waited + 1))
    done
    local mpirun_pid rank0="" rank1="" pid status=0
    mpirun_pid=$(pgrep -P "$runner" -x mpirun)
    # Ranks by their OpenMPI rank, not by process id order.
    for pid in $(pgrep -P "$mpirun_pid" -x quadmr); do
      case "$(tr '\0' '\n' < "/proc/$pid/environ" | grep '^OMPI_COMM_WORLD_RANK=')" in
        *=0) rank0=$pid ;;
        *=1) rank1=$pid ;;
      esac
    done
    [ -n "$rank0" ] && [ -n "$rank1" ] || { echo "mpi signal: ranks 0 and 1 not found"; exit 1; }
    case "$target" in
      mpirun) kill -TERM "$mpirun_pid" ;;
      rank1) kill -TERM "$rank1" ;;
      rank0) kill -TERM "$rank0" ;;
    esac
    wait "$runner" || status=$?
    [ "$status" -ne 124 ] || { echo "mpi signal ($target): hung (timeout)"; exit 1; }
    # (A rank mpirun killed as it left may take a moment to end; an ended one may wait
    # as a zombie to be reaped by init.)
    for pid in "$rank0" "$rank1"; do
      waited=0
      while [ -n "$(runs "$pid")" ] && [ $waited -lt 50 ]; do sleep 0.1; waited=$((waited + 1)); done
      [ -z "$(runs "$pid")" ] || { echo "mpi signal ($target): rank $pid still runs: $(runs "$pid")"; exit 1; }
    done
    grep -q '"status": "interrupted"' "$out/sig/stability/meta.json" \
      || { echo "mpi signal ($target): no interrupted meta.json"; cat "$out/sig.log"; exit 1; }
    grep -q 'quadmr: interrupted (SIGTERM)' "$out/sig.log" \
      || { echo "mpi signal ($target): no message"; cat "$out/sig.log"; exit 1; }
    echo "mpi signal to $target: interrupted (mpirun exit $status)"
  done
}

# Issue 34 item 4: the distributed swarm builds on each rank only its block and, with
# integrator.path = batched, steps it with rk4 on the swarm's vector kernels.  N = 64,
# K = 2 and 4, rk4 h = 0.01 to t = 1 (every state, every 0.1 s): the np 2 and np 3
# CSVs equal the serial batched run's to 1e-12 relative (compare_results --rtol 1e-12
# --atol 0) and byte for byte (cmp: the same operations on the same numbers), for the
# swarm, the fleet (params.active = 0.25) and the 16-state vehicle; and each rank's
# state is its block: n N_r doubles (N_r = 32 on 2 ranks, 21 21 22 on 3), with N_r + K
# vehicles' data held (its own and the halo's), from the run record on standard error.
swarm_block() {
  local np k extra states common
  for k in 2 4; do
    while IFS='|' read -r -u 3 np extra states; do
      # shellcheck disable=SC2206  # $extra: zero or more words, split on purpose
      common=(simulate --set model=swarm --set params.N=64 --set "params.K=$k" --set t_final=1
              --set output_dt=0.1 --set integrator.name=rk4 --set integrator.h=0.01
              --set integrator.path=batched --output states $extra)
      rm -rf "$out/s" "$out/p" && mkdir -p "$out/s" "$out/p"
      timeout 120 "$build/quadmr" "${common[@]}" --out "$out/s/swarm.csv" 2> "$out/s.log" ||
        { cat "$out/s.log"; exit 1; }
      timeout 120 mpirun --allow-run-as-root --oversubscribe -np "$np" "$build/quadmr" "${common[@]}" \
        --out "$out/p/swarm.csv" 2> "$out/p.log" < /dev/null || { cat "$out/p.log"; exit 1; }
      grep -q "rk4 (batched) on swarm (64 vehicles on $np MPI ranks)" "$out/p.log" ||
        { cat "$out/p.log"; echo "mpi swarm-block: not the batched rk4 on $np ranks"; exit 1; }
      /usr/bin/python3 "$source_dir/report/compare_results.py" "$out/s" "$out/p" --rtol 1e-12 --atol 0 ||
        { echo "mpi swarm-block: np $np K=$k $extra differs from the serial batched run"; exit 1; }
      cmp "$out/s/swarm.csv" "$out/p/swarm.csv" ||
        { echo "mpi swarm-block: np $np K=$k $extra is not byte-identical"; exit 1; }
      local n=12
      case "$extra" in *rotors*) n=16 ;; esac
      local want_states="" want_held="" r
      for r in $states; do want_states+="$((n * r)) "; want_held+="$((r + k)) "; done
      grep -q "block states per rank ${want_states% } (of $((n * 64))), held vehicles per rank ${want_held% };" \
        "$out/p.log" || { cat "$out/p.log"; echo "mpi swarm-block: np $np K=$k: blocks not ${want_states% }"; exit 1; }
    done 3<<'RUNS'
2||32 32
3||21 21 22
2|--set params.active=0.25|32 32
2|--set params.vehicle=rotors|32 32
RUNS
  done
  echo "mpi swarm-block: ok"
}

# Issue 34 item 4: scripts/weak-scaling.sh on a tiny swarm (64 vehicles per rank, 2 rk4
# steps; mr-fleet, refused distributed, must give a "refused" row, not stop the table).
# The CSV's numbers are the run record's: on 2 ranks the ring (K = 2) gives each rank
# 2 halo vehicles, 2 x 24 bytes sent per rank, 96 per exchange over both ranks, and rk4
# exchanges before each of its 4 stages: 384 bytes per step; on one rank 0; every rank's
# share is 64 vehicles; the speed-up table has the 2-rank N = 128 run on 1 and 2 ranks.
weak_scaling() {
  WEAK_SCALING_PER_RANK=64 WEAK_SCALING_STEPS=2 WEAK_SCALING_METHODS="rk4 mr-fleet" timeout 300 \
    bash "$source_dir/scripts/weak-scaling.sh" "$build" "$out/ws" 2> "$out/ws.log" < /dev/null ||
    { cat "$out/ws.log"; exit 1; }
  local csv="$out/ws/weak_scaling.csv"
  cat "$csv"
  # method,ranks,N,N_per_rank,status,...,steps(7),...,halo_bytes_per_exchange(17),halo_bytes_per_step(18)
  awk -F, '$1 == "rk4" && $2 == 1 && $3 == 64 && $4 == 64 && $5 == "ok" && $7 == 2 && $17 == 0 && $18 == 0 { f = 1 }
           END { exit !f }' "$csv" || { echo "mpi weak-scaling: no rk4 1-rank row with 0 halo bytes"; exit 1; }
  awk -F, '$1 == "rk4" && $2 == 2 && $3 == 128 && $4 == 64 && $5 == "ok" && $7 == 2 && $11 == 8 && $17 == 96 && $18 == 384 &&
           $12 > 0 && $13 > 0 && $14 != "" && $15 >= $16 && $16 > 0 { f = 1 }
           END { exit !f }' "$csv" || { echo "mpi weak-scaling: the rk4 2-rank row is not 8 exchanges, 96 bytes each, 384 per step"; exit 1; }
  awk -F, '$1 == "rk4" && $2 == 1 && $3 == 128 && $5 == "ok" { f = 1 } END { exit !f }' "$csv" ||
    { echo "mpi weak-scaling: no 1-rank run at the 2-rank N"; exit 1; }
  grep -q '^mr-fleet,2,128,64,refused,"integrator.name' "$csv" ||
    { echo "mpi weak-scaling: mr-fleet is not a refused row naming integrator.name"; exit 1; }
  grep -q '^rk4,128,' "$out/ws/speedup.csv" || { cat "$out/ws/speedup.csv"; echo "mpi weak-scaling: no speed-up row"; exit 1; }
  grep -q '"vehicles_per_rank": "64"' "$out/ws/meta.json"
  echo "mpi weak-scaling: ok"
}

case "$case_name" in
  signal) signal_ends_every_rank ;;
  study-work-precision | study-crossover | study-scale | study-table2 | study-speedup)
    same_study "${case_name#study-}" 2
    ;;
  study-stability)
    same_study stability 2
    same_study stability 3
    ;;
  split-fails) study_fails split-fails work-precision QUADMR_FAIL_WORK_PRECISION_RUN ;;
  same-files)
    timeout 600 "$build/quadmr" study control --quick --out "$out/serial" 2> "$out/serial.log"
    timeout 600 "${mpirun[@]}" "$build/quadmr" study control --quick --out "$out/mpi" \
      2> "$out/mpi.log" || { cat "$out/mpi.log"; exit 1; }
    /usr/bin/python3 "$source_dir/report/compare_results.py" "$out/serial" "$out/mpi"
    grep -q '"mpi_ranks": 2' "$out/mpi/control/meta.json"
    grep -q '"mpi_ranks": 1' "$out/serial/control/meta.json"
    # Progress and the closing line come from rank 0 only.
    [ "$(grep -c 'results in' "$out/mpi.log")" = 1 ] || { cat "$out/mpi.log"; exit 1; }
    echo "mpi same-files: ok"
    ;;
  rank-fails) study_fails rank-fails control QUADMR_FAIL_CONTROL_RUN ;;
  swarm) swarm_distributed ;;
  swarm-block) swarm_block ;;
  weak-scaling) weak_scaling ;;
  *) echo "tests/mpi/run.sh: unknown case '$case_name' (valid: signal, same-files, rank-fails, study-work-precision, study-stability, study-crossover, study-scale, study-table2, study-speedup, split-fails, swarm, swarm-block, weak-scaling)" >&2; exit 2 ;;
esac
