#!/usr/bin/env bash
# The walker's λ study cut into shards and run on every core of this machine, then merged:
# the merged CSV is byte for byte the one `walker lambda-study` writes in one process.
#   scripts/cluster/local-lambda-study.sh [STUDY FLAGS…]
#   e.g. scripts/cluster/local-lambda-study.sh --task torque --iters 400 --eval-every 10
# Environment: SHARDS (default: the number of runs, 25 for 5 λ × 5 seeds), JOBS (processes at
# once, default nproc), OUT (default study-out), WALKER (default target/release/walker, built if
# missing).
set -euo pipefail
cd "$(dirname "$0")/../.."
WALKER=${WALKER:-target/release/walker}
OUT=${OUT:-study-out}
SHARDS=${SHARDS:-25}
JOBS=${JOBS:-$(nproc)}
[ -x "$WALKER" ] || cargo build --release --features walker --bin walker
mkdir -p "$OUT"
seq 0 $((SHARDS - 1)) | xargs -P "$JOBS" -I{} \
  "$WALKER" lambda-study --threads 1 --shard "{}/$SHARDS" --out "$OUT" --md "$OUT" "$@"
"$WALKER" lambda-study --merge "$SHARDS" --out "$OUT" --md "$OUT" "$@"
