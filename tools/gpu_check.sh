#!/usr/bin/env bash
# The GPU check: one NVIDIA GPU, ~16 cores, 8 minutes. Prints the device; measures
# ResNet34 BC and inverse pre-training through arl-train with the real shard loader
# (bf16 and fp32; BC also with torch.compile, and with JPEG decoded on the GPU) against
# the bare step of the same model; the loader's images/s with 4, 8 and 16
# workers; and runs the paper-scale pipeline on a small paper_*-configured set
# (collect, pre-train, probe, drive 2 routes). Writes OUT/gpu_check.jsonl (every
# figure, one JSON object per line) and OUT/gpu.md (the summary: docs/results/gpu.md).
#
#   tools/gpu_check.sh [--out DIR (runs/gpu_check/DATE)] [--work DIR (OUT/work)] [--budget S] [--cpu]
#
# --cpu (or ARL_GPU_CHECK_CPU=1): every part at toy sizes on the CPU, to test the check
# itself without a GPU (a few minutes on 2 cores; its numbers mean nothing for a GPU).
# Each part runs under a time limit (its share of --budget, default 480 s, plus what
# earlier parts left unused); a part that runs out is stopped, recorded as "timeout",
# and the next begins. The exit status is 0 only if every part finished.
set -u -o pipefail

CPU_MODE=${ARL_GPU_CHECK_CPU:-0}
OUT="runs/gpu_check/$(date +%Y-%m-%d_%H-%M-%S)"
WORK=""
BUDGET=""
while [ $# -gt 0 ]; do
    case "$1" in
        --cpu) CPU_MODE=1 ;;
        --out) OUT="$2"; shift ;;
        --work) WORK="$2"; shift ;;
        --budget) BUDGET="$2"; shift ;;
        -h|--help) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "error: unknown argument '$1' (see --help)" >&2; exit 2 ;;
    esac
    shift
done
WORK=${WORK:-$OUT/work}
mkdir -p "$OUT/logs" "$WORK" || exit 2
OUT=$(cd "$OUT" && pwd)
WORK=$(cd "$WORK" && pwd)
JSONL="$OUT/gpu_check.jsonl"
: > "$JSONL"
export SDL_VIDEODRIVER=offscreen WANDB_MODE=offline PYTHONUNBUFFERED=1
export ARL_CACHE_DIR="$WORK/cache"

ARL=$(command -v arl) || { echo "error: the 'arl' command is not installed here (pip install -e .)" >&2; exit 2; }
PY=$(dirname "$ARL")/python
[ -x "$PY" ] || PY=python
HERE=$(cd "$(dirname "$0")" && pwd)

if [ "$CPU_MODE" = "1" ]; then
    # toy sizes and the tiny encoder; torch.compile is left out (minutes of compiling on 2
    # cores); one thread per process, as the check's processes share the cores
    export OMP_NUM_THREADS=1
    COLLECT=(--episodes 6 --frames 60 --test-episodes 2 --test-frames 60 --collect-workers 2)
    LOADER=(--workers 1 2 --batch-size 16 --repeats 2)
    TRAIN=(--encoders tiny --batch-size 16 --workers 1 --warmup 3 --steps 12 --repeats 3 --device cpu)
    COMPILE=(false)
    FP32_CASES=(--objectives bc)
    SMOKE=(--trainer cpu --encoders tiny --batch-size 8 --loader-workers 1 --steps 10 --linear-steps 200
           --finetune-steps 5 --labelled-fraction 0.5 --max-steps 100 --max-route-m 100)
    LIMITS=(device:60 collect:90 loader:90 train_bf16:150 train_fp32:75 train_decode:75 smoke:210)
else
    COLLECT=(--episodes 64 --frames 250 --test-episodes 8 --test-frames 150)
    LOADER=(--workers 4 8 16 --batch-size 120 --repeats 3)
    TRAIN=(--encoders resnet34 --batch-size 120 --warmup 30 --steps 150 --repeats 3)
    COMPILE=(false true)
    FP32_CASES=(--objectives bc inverse)
    SMOKE=(--steps 300 --linear-steps 2000 --finetune-steps 200 --max-steps 600 --max-route-m 150)
    # seconds; estimates for an H100 and 16 cores (torch.compile of ResNet34 about a minute)
    LIMITS=(device:20 collect:65 loader:70 train_bf16:145 train_fp32:45 train_decode:35 smoke:100)
fi
DATA="$WORK/data/paper_t1_50h"
DEFAULT_BUDGET=0
for s in "${LIMITS[@]}"; do DEFAULT_BUDGET=$((DEFAULT_BUDGET + ${s#*:})); done
BUDGET=${BUDGET:-$DEFAULT_BUDGET}

# the parts: each appends arl bench's JSON lines to $JSONL, progress to logs/PART.log
part_device() {
    "$ARL" bench device
    if [ "$CPU_MODE" != "1" ]; then nvidia-smi >&2 || echo "warning: nvidia-smi failed" >&2; fi
}
part_collect() { "$ARL" bench pipeline --work "$WORK" --stages collect "${COLLECT[@]}"; }
# a part with several commands runs them all and fails if one did
part_loader() {
    local rc=0
    "$ARL" bench loader --data "$DATA" "${LOADER[@]}" --modes frames --decode workers device || rc=$?
    "$ARL" bench loader --data "$DATA" "${LOADER[@]}" --modes pairs --decode workers || rc=$?
    return $rc
}
part_train_bf16() {  # BC with and without torch.compile, then the inverse model
    local rc=0
    "$ARL" bench train --data "$DATA" "${TRAIN[@]}" --precision bf16-mixed --objectives bc --compile "${COMPILE[@]}" \
        --out "$WORK/train" || rc=$?
    "$ARL" bench train --data "$DATA" "${TRAIN[@]}" --precision bf16-mixed --objectives inverse --out "$WORK/train" || rc=$?
    return $rc
}
part_train_fp32() { "$ARL" bench train --data "$DATA" "${TRAIN[@]}" --precision 32-true "${FP32_CASES[@]}" --out "$WORK/train"; }
part_train_decode() { "$ARL" bench train --data "$DATA" "${TRAIN[@]}" --precision bf16-mixed --objectives bc --decode device --out "$WORK/train"; }
part_smoke() { "$ARL" bench pipeline --work "$WORK" --stages train probe drive "${SMOKE[@]}"; }

if [ "$CPU_MODE" != "1" ]; then
    "$PY" -c "import torch, sys; sys.exit(0 if torch.cuda.is_available() else 1)" || {
        echo "error: torch sees no CUDA GPU here; run with --cpu to test the check on a CPU" >&2; exit 2; }
fi

# Ctrl-C or a kill stops the running part with all it started (timeout leads its own process group)
PART_PID=""
trap 'echo "gpu_check: interrupted" >&2; [ -n "$PART_PID" ] && kill -TERM -- "-$PART_PID" 2>/dev/null; exit 130' INT TERM
START=$(date +%s)
SPARE=0
echo "gpu_check: $( [ "$CPU_MODE" = 1 ] && echo "CPU mode, toy sizes" || echo "GPU mode" ), budget ${BUDGET} s, out $OUT" >&2
for s in "${LIMITS[@]}"; do
    name=${s%%:*}
    limit=$((BUDGET * ${s#*:} / DEFAULT_BUDGET + SPARE))
    left=$((BUDGET - ($(date +%s) - START)))
    [ "$limit" -gt "$left" ] && limit=$left
    if [ "$limit" -lt 5 ]; then
        status=skipped; rc=0; seconds=0
    else
        t0=$(date +%s)
        # a function in a child bash, so that timeout stops it with everything it started
        timeout -k 15 "$limit" bash -c "$(declare -p ARL CPU_MODE WORK DATA COLLECT LOADER TRAIN COMPILE FP32_CASES SMOKE); $(declare -f "part_$name"); part_$name" \
            >> "$JSONL" 2> "$OUT/logs/$name.log" &
        PART_PID=$!
        wait "$PART_PID"
        rc=$?
        PART_PID=""
        seconds=$(($(date +%s) - t0))
        case $rc in 0) status=ok ;; 124|137) status=timeout ;; *) status=failed ;; esac
    fi
    SPARE=$((limit - seconds)); [ "$SPARE" -lt 0 ] && SPARE=0
    printf '{"name": "part", "part": "%s", "status": "%s", "rc": %d, "seconds": %d, "limit_s": %d}\n' \
        "$name" "$status" "$rc" "$seconds" "$limit" >> "$JSONL"
    echo "gpu_check: $name: $status in ${seconds} s (limit ${limit} s; log $OUT/logs/$name.log)" >&2
    [ "$name" = device ] && grep '"name": "device"' "$JSONL" >&2
done

"$PY" "$HERE/gpu_summary.py" "$JSONL" > "$OUT/gpu.md" || exit 1
cat "$OUT/gpu.md"
echo "" >&2
echo "gpu_check: wrote $JSONL and $OUT/gpu.md" >&2
grep -q '"status": "ok"' "$JSONL" && ! grep -q '"status": "\(failed\|timeout\|skipped\)"' "$JSONL"
