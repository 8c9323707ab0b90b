#!/usr/bin/env bash
# One training step of the harness (Rust, burn flex, criterion) next to the same step in
# PyTorch (benches/torch_step.py), at the mini profile (224x64, batch 4, 3 frames).
#
#   bash benches/compare.sh            # 2 threads (the machine's cores)
#   THREADS=1 bash benches/compare.sh
#   SKIP_RUST=1 bash benches/compare.sh   # PyTorch only (reads no Rust estimate)
#
# Rows of the table:
#   S2                  Rust: train/step_s2_224x64_b4/S2 (S2 at step 0). PyTorch: --row S2.
#   M3 step 0           Rust: train/m3_parts_224x64_b4/step_before_motion (motion map not
#                       started: depth net on the target only). PyTorch: --before-motion.
#   M3 step 100         Rust: train/step_m3_224x64_b4/ResNet-18 (config.steps: motion map on,
#                       depth net on all three frames, motion net on both pairs).
# The Rust median is criterion's median.point_estimate (ns) from
# <target>/criterion/<group>/<id>/new/estimates.json, read only when this run wrote it.
#
# Threads: RAYON_NUM_THREADS for Rust, torch.set_num_threads for PyTorch, the same number.
# Run it on an idle machine. PyTorch runs with OpenMP's default wait policy (spinning), its
# fastest on an idle machine (2026-12-16, 2 threads: S2 0.60 s per step by default, 1.20 s
# with OMP_WAIT_POLICY=PASSIVE); with a second busy process on this 2-core machine the
# default collapses instead (19.8 s per S2 step: each parallel region waits for a
# descheduled thread), and PASSIVE is the better choice. Set OMP_WAIT_POLICY to choose; the
# table prints the policy in force.
set -euo pipefail

cd "$(dirname "$0")/.."
THREADS="${THREADS:-2}"
TORCH_STEPS="${TORCH_STEPS:-5}"
TORCH_WARMUP="${TORCH_WARMUP:-2}"
VENV=.venv-torch
TARGET_DIR="${CARGO_TARGET_DIR:-target}"
CPU_INDEX=https://download.pytorch.org/whl/cpu
# OMP_WAIT_POLICY: PyTorch's default unless the caller sets it (see above).

# (i) the PyTorch environment
if ! "$VENV/bin/python" -c 'import torch, torchvision' 2>/dev/null; then
    python3 -m venv "$VENV"
    if python3 -c "import urllib.request, sys; urllib.request.urlopen(sys.argv[1] + '/torch/', timeout=15)" \
        "$CPU_INDEX" 2>/dev/null; then
        echo "installing CPU torch + torchvision from $CPU_INDEX" >&2
        "$VENV/bin/pip" install --index-url "$CPU_INDEX" torch torchvision
    else
        # The CPU index is not reachable here: PyPI's Linux wheels (they bring the CUDA
        # runtime packages along, several GB, unused on CPU).
        echo "CPU index unreachable; installing torch + torchvision from PyPI" >&2
        "$VENV/bin/pip" install torch torchvision
    fi
fi

# (ii) the Rust benches
declare -A RUST_ID=(
    [S2]="train/step_s2_224x64_b4/S2"
    [M3-0]="train/m3_parts_224x64_b4/step_before_motion"
    [M3-100]="train/step_m3_224x64_b4/ResNet-18"
)
stamp="$(mktemp)"
trap 'rm -f "$stamp"' EXIT
if [[ -z "${SKIP_RUST:-}" ]]; then
    filter="^(${RUST_ID[S2]}|${RUST_ID[M3-0]}|${RUST_ID[M3-100]})\$"
    RAYON_NUM_THREADS="$THREADS" cargo bench --bench main -- "$filter" \
        --warm-up-time 1 --measurement-time 8 --sample-size 10
fi

# Criterion median in seconds, or "no bench" when this run did not write the estimate.
rust_median() {
    local id="$1" file
    file="$TARGET_DIR/criterion/$(echo "$id" | cut -d/ -f1-2 | tr '/' '_')/$(echo "$id" | cut -d/ -f3)/new/estimates.json"
    if [[ -f "$file" && "$file" -nt "$stamp" ]]; then
        python3 -c "import json, sys; print('%.3f' % (json.load(open(sys.argv[1]))['median']['point_estimate'] / 1e9))" "$file"
    else
        echo "no bench"
    fi
}

# (iii) the PyTorch step
torch_median() {
    local line
    line="$("$VENV/bin/python" benches/torch_step.py "$@" --threads "$THREADS" \
        --steps "$TORCH_STEPS" --warmup "$TORCH_WARMUP")"
    echo "$line" >&2
    echo "$line" | sed -n 's/.* median_s=\([0-9.]*\) .*/\1/p'
}

declare -A TORCH_S
TORCH_S[S2]="$(torch_median --row S2)"
TORCH_S[M3-0]="$(torch_median --row M3 --before-motion)"
TORCH_S[M3-100]="$(torch_median --row M3)"

# (iv) the table
torch_version="$("$VENV/bin/python" -c 'import torch, torchvision; print(torch.__version__, torchvision.__version__)')"
echo
echo "date $(date -u +%Y-%m-%dT%H:%MZ), $(uname -m), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
echo "threads $THREADS (RAYON_NUM_THREADS / torch.set_num_threads), OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-default}, torch torchvision $torch_version"
echo "PyTorch: median of $TORCH_STEPS steps after $TORCH_WARMUP; Rust: criterion median of 10 samples"
printf '%-34s %10s %12s %14s\n' "row" "ours (s)" "PyTorch (s)" "ours/PyTorch"
for key in S2 M3-0 M3-100; do
    case "$key" in
        S2) label="S2 step 0" ;;
        M3-0) label="M3 step 0 (before motion map)" ;;
        M3-100) label="M3 step 100 (motion map on)" ;;
    esac
    ours="$(if [[ -n "${SKIP_RUST:-}" ]]; then echo "not run"; else rust_median "${RUST_ID[$key]}"; fi)"
    theirs="${TORCH_S[$key]}"
    if [[ "$ours" =~ ^[0-9.]+$ ]]; then
        ratio="$(python3 -c "import sys; print('%.2f' % (float(sys.argv[1]) / float(sys.argv[2])))" "$ours" "$theirs")"
    else
        ratio="-"
    fi
    printf '%-34s %10s %12s %14s\n' "$label" "$ours" "$theirs" "$ratio"
done
