#!/usr/bin/env bash
# The solver check of docs/performance.md ("The solver"): the 1,000-gait
# sweep of the boxfish at rtol 1e-11 (DOP853) and with each candidate method
# and tolerance, then the worst relative error of every column of the
# sweep's CSV against the tight run. Needs the release CLI
# (`cargo build --release -p boxfish`) and python3; about two minutes on two
# cores. Usage: scripts/solver-grid.sh [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-target/solver-grid}
mkdir -p "$out"
bin=target/release/boxfish
grid=(--duration 20 --grid f=0.5:2.45:0.05 --grid K_T=10:34:1 --jobs 2)
run() { # METHOD RTOL
    local csv="$out/$1_$2.csv"
    rm -f "$csv" "${csv%.csv}.sweep.toml"
    echo "== $1 at rtol $2"
    "$bin" sweep forward "${grid[@]}" --set "method=$1" --set "rtol=$2" \
        --set "atol=$(python3 -c "print($2 * 1e-3)")" --out "$csv" | tail -1
}
run dop853 1e-11
for m in "dop853 3e-5" "dop853 1e-5" "dop853 1e-6" "dopri5 1e-5" "dopri5 3e-6" "dopri5 1e-6"; do
    run $m
done
python3 - "$out" <<'PY'
import csv, glob, sys
out = sys.argv[1]
load = lambda p: {(r["f"], r["K_T"]): r for r in csv.DictReader(open(p))}
ref = load(f"{out}/dop853_1e-11.csv")
cols = ["mean_speed_m_s", "yaw_p2p_deg", "mean_thrust_n", "mean_power_w", "peak_torque_nm", "cost_of_transport"]
print("| method, rtol | " + " | ".join(cols) + " |")
for p in sorted(glob.glob(f"{out}/*.csv")):
    if p.endswith("1e-11.csv"):
        continue
    rows = load(p)
    worst = [max(abs(float(rows[k][c]) / float(ref[k][c]) - 1) for k in ref if float(ref[k][c]) != 0) for c in cols]
    name = p.split("/")[-1][:-4].replace("_", ", ")
    print(f"| {name} | " + " | ".join(f"{w:.1e}" for w in worst) + " |")
PY
