#!/usr/bin/env bash
# Cost as the robot grows: the N-link fish family (a carangiform head and N
# equal yawing tail links, model-spec/families/write_nlink.py) for N = 1..MAX,
# added to a clean copy of the committed workspace, generated, compiled in
# release and measured by the `models` bench (one evaluation of the
# generated equations, one evaluation of the num-dual reference's M and
# forcing, the 20 s forward run). Prints the generator's time and operation
# counts per N, then criterion's figures. The repository is not touched.
#
#     scripts/nlink-cost.sh [MAX]        # MAX defaults to 5
#
# Environment: NLINK_WORK (the copy, default /tmp/boxfish-nlink),
# CARGO_TARGET_DIR (default: inside the copy), BOXFISH_CODEGEN_TARGET_DIR
# (default: this repository's target/codegen, so Symbolica is compiled once).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
max=${1:-5}
work=${NLINK_WORK:-/tmp/boxfish-nlink}
rm -rf "$work"
mkdir -p "$work"
git -C "$root" archive HEAD | tar -x -C "$work"
python3 "$root/model-spec/families/write_nlink.py" "$work/model-spec/specs" --max "$max"
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$work/target}
export BOXFISH_CODEGEN_TARGET_DIR=${BOXFISH_CODEGEN_TARGET_DIR:-$root/target/codegen}
cd "$work"
start=$(date +%s)
cargo build --release --locked -p boxfish --bench models 2>&1 | grep -v "^warning: boxfish-generated" || true
echo "generation and release build: $(( $(date +%s) - start )) s"
out=$(ls -d "$CARGO_TARGET_DIR"/release/build/boxfish-generated-*/out | head -1)
echo
echo "N  derivation+emission  operation counts (after CSE)"
for n in $(seq 1 "$max"); do
    t=$(sed -n 's/^derivation and emission: //p' "$out/nlink_$n.timing.txt")
    ops=$(sed -n '3s/^\/\/ Operation counts per evaluation (after CSE): //p' "$out/nlink_$n.rs")
    echo "$n  $t  $ops"
done
echo
cargo bench --locked -p boxfish --bench models -- --noplot "model nlink"
