#!/usr/bin/env bash
# Issue 36's targets, native SUNDIALS beside quadmr in one run, as a CSV the report reads:
# SUNDIALS' own ark_brusselator1D_imexmri.c, compiled from the -dev package's examples
# folder with Tf = T (its band solvers, its settings: hs = 0.001, hf = hs / 10,
# reltol = 1e-12, abstol = 1e-14), against build/brusselator1d_native_probe
# (bench/probes/brusselator1d_native.cc: arkode-mri on the same split with its sparse
# dfF/dy and dfS/dy through KLU), solve types 0, 2, 3, each side REPS times alternately,
# the least CPU time (user + sys of the native process; the probe's thread CPU time of
# the run) taken.  Both sides print the rms of u, v, w at T: the CSV carries them and
# their largest difference, so a ratio is only read where the two agree.
#   bench/native_comparison.sh BUILD_DIR OUT_CSV [T] [REPS]     (T = 1, REPS = 3)
# Columns: problem,solve_type,method,t_final,native_cpu_s,quadmr_cpu_s,ratio,target,
# within_target,native_rms_u,native_rms_v,native_rms_w,quadmr_rms_u,quadmr_rms_v,
# quadmr_rms_w,max_rms_difference.  Targets (issue 36): type 0 <= 2x, 2 and 3 <= 1.5x;
# then reaction_diffusion_mri (its one rms in the _u columns) <= 1.2x.
set -euo pipefail
build="$(cd "$1" && pwd)"
out="$2"
T="${3:-1}"
reps="${4:-3}"
example=/usr/share/doc/libsundials-dev/examples/arkode/C_serial/ark_brusselator1D_imexmri.c
probe="$build/brusselator1d_native_probe"
if [[ ! -f "$example" ]]; then
  echo "native_comparison.sh: $example not installed (libsundials-dev's examples)" >&2
  exit 1
fi
if [[ ! -x "$probe" ]]; then
  echo "native_comparison.sh: $probe not built (cmake --build BUILD_DIR --target brusselator1d_native_probe)" >&2
  exit 1
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sed 's|realtype Tf = RCONST(10.0);|realtype Tf = RCONST(TF_VALUE);|' "$example" > "$tmp/native.c"
gcc -O3 -DTF_VALUE="$T" -o "$tmp/native" "$tmp/native.c" -lsundials_arkode -lsundials_nvecserial \
  -lsundials_sunmatrixband -lsundials_sunlinsolband -lm
echo "native_comparison.sh: load before: $(uptime)" >&2
rows="$tmp/rows.csv"
: > "$rows"
for type in 0 2 3; do
  for ((rep = 0; rep < reps; ++rep)); do
    # The native example: CPU from /usr/bin/time, the last printed row (t = T).
    # (in $tmp: the example writes its fields to bruss1D_*.txt in the working directory)
    (cd "$tmp" && /usr/bin/time -f "%U %S" -o "$tmp/time" ./native "$type" 0.001 > "$tmp/native.out")
    native_cpu=$(awk '{ printf "%.6f", $1 + $2 }' "$tmp/time")
    native_row=$(awk 'NF == 4 && $1 ~ /^[0-9.]+$/ { row = $2 "," $3 "," $4 } END { print row }' "$tmp/native.out")
    ours=$("$probe" "$T" csv "$type")
    echo "$type,$native_cpu,$native_row,$ours" >> "$rows"
  done
done
# ark_reaction_diffusion_mri.c (1001 states, fully explicit: MIS_KW3 over
# KNOTH_WOLKE_3_3, hs = 0.001, hf = 2e-5) against build/reaction_diffusion_mri_native_probe;
# the example writes its solution at every output (heat1D.txt), in its own time.
rd_example=/usr/share/doc/libsundials-dev/examples/arkode/C_serial/ark_reaction_diffusion_mri.c
rd_probe="$build/reaction_diffusion_mri_native_probe"
if [[ -f "$rd_example" && -x "$rd_probe" ]]; then
  sed 's|realtype Tf = RCONST(3.0);|realtype Tf = RCONST(TF_VALUE);|' "$rd_example" > "$tmp/rd.c"
  gcc -O3 -DTF_VALUE="$T" -o "$tmp/rd" "$tmp/rd.c" -lsundials_arkode -lsundials_nvecserial -lm
  for ((rep = 0; rep < reps; ++rep)); do
    (cd "$tmp" && /usr/bin/time -f "%U %S" -o "$tmp/time" ./rd > "$tmp/rd.out")
    native_cpu=$(awk '{ printf "%.6f", $1 + $2 }' "$tmp/time")
    native_rms=$(awk 'NF == 2 && $1 ~ /^[0-9.]+$/ { rms = $2 } END { print rms }' "$tmp/rd.out")
    ours=$("$rd_probe" "$T")
    echo "rd,$native_cpu,$native_rms,$ours" >> "$rows"
  done
else
  echo "native_comparison.sh: reaction_diffusion_mri skipped ($rd_example or $rd_probe missing)" >&2
fi
echo "native_comparison.sh: load after: $(uptime)" >&2
mkdir -p "$(dirname "$out")"
/usr/bin/python3 - "$rows" "$out" "$T" <<'EOF'
import csv, sys
rows, out, t_final = sys.argv[1], sys.argv[2], sys.argv[3]
methods = {0: "MIS_KW3 / ESDIRK-3-3", 2: "MRI_GARK_ESDIRK34a / ERK-3-3", 3: "MRI_GARK_ESDIRK34a / ESDIRK-3-3",
           "rd": "MIS_KW3 / KNOTH_WOLKE_3_3"}
targets = {0: 2.0, 2: 1.5, 3: 1.5, "rd": 1.2}
best = {}
for r in csv.reader(open(rows)):
    if r[0] == "rd":  # rd, native cpu, native rms, then rd,explicit,none,cpu,rms,nsts,nstf,ok
        t, native_cpu, native_rms = "rd", float(r[1]), [float(r[2])]
        ours_cpu, ours_rms, ok = float(r[6]), [float(r[7])], r[10] == "1"
    else:  # type, native cpu, native rms u v w, then type,how,solver,cpu,rms u v w,nsts,nstf,ok
        t = int(r[0])
        native_cpu, native_rms = float(r[1]), [float(x) for x in r[2:5]]
        ours_cpu, ours_rms, ok = float(r[8]), [float(x) for x in r[9:12]], r[14] == "1"
    if not ok:
        sys.exit(f"native_comparison.sh: quadmr's type {t} run failed")
    b = best.setdefault(t, {"native": native_cpu, "ours": ours_cpu, "nrms": native_rms, "orms": ours_rms})
    b["native"], b["ours"] = min(b["native"], native_cpu), min(b["ours"], ours_cpu)
with open(out, "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["problem", "solve_type", "method", "t_final", "native_cpu_s", "quadmr_cpu_s", "ratio", "target",
                "within_target", "native_rms_u", "native_rms_v", "native_rms_w", "quadmr_rms_u", "quadmr_rms_v",
                "quadmr_rms_w", "max_rms_difference"])
    for t, b in best.items():
        ratio = b["ours"] / b["native"]
        diff = max(abs(a - c) for a, c in zip(b["nrms"], b["orms"]))
        pad = [""] * (3 - len(b["nrms"]))  # reaction_diffusion prints one rms
        w.writerow(["brusselator1D" if t != "rd" else "reaction_diffusion_mri", "" if t == "rd" else t,
                    methods[t], t_final, f"{b['native']:.3f}", f"{b['ours']:.3f}", f"{ratio:.2f}",
                    targets[t], "yes" if ratio <= targets[t] else "no", *(f"{x:.6f}" for x in b["nrms"]), *pad,
                    *(f"{x:.6f}" for x in b["orms"]), *pad, f"{diff:.1e}"])
print(open(out).read(), end="")
EOF
