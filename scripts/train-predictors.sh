#!/usr/bin/env bash
# Trains the shipped predictors (never run by CI): both protocols, both
# architectures, three seeds, 3-channel models (θx, θy, θz in, 3 × 40 out), on the glove datasets of two motion families
# (the third, via-points, is held out for the evaluation).
#
#   scripts/train-predictors.sh            # the budgeted run the shipped models come from
#   FULL=1 scripts/train-predictors.sh     # every protocol run to its own end (200 epochs / early stopping)
#   scripts/train-predictors.sh tuned-long # the shipped attention-CNN: the tuned protocol, seed 2,
#                                          # alone on the machine, two threads, budget LONG_S (2400)
#
# Budgets (wall-clock seconds per run, 0 = none): TUNED_S (840), PAPER_S (360).
# Writes models/runs/<protocol>/<arch>-s<seed>.safetensors (+ _training.json,
# _loss.png) and logs to models/runs/<protocol>/<arch>-s<seed>.log; two
# queues (attention-CNN, LSTM) run side by side, one thread each.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
SEEDS=${SEEDS:-"0 1 2"}
if [[ -n "${FULL:-}" ]]; then TUNED_S=0; PAPER_S=0; fi
TUNED_S=${TUNED_S:-840}
PAPER_S=${PAPER_S:-360}
for m in move-and-wait sines via-points; do
    f=data/dataset-$m.safetensors
    [[ $m == move-and-wait ]] && f=data/dataset.safetensors
    [[ -f $f ]] || cargo run -q -p telehand-intent --release --example export_dataset -- --motion "$m" --out "$f"
done
DATA="--dataset data/dataset.safetensors data/dataset-sines.safetensors"
COMMON="$DATA --axes channels --m 40 --threads 1 --no-progress --max-val-windows 20000"
TUNED="--epochs 200 --patience 5 --batch 256 --lr 1e-3 --max-seconds $TUNED_S"
PAPER="--epochs 200 --patience 10 --batch 16 --lr 1e-4 --max-seconds $PAPER_S"
queue() {
    local arch=$1; shift
    local extra=""
    [[ $arch == lstm ]] && extra="--hidden 64 --layers 2"
    for proto in tuned paper; do
        local args=$TUNED
        [[ $proto == paper ]] && args=$PAPER
        mkdir -p models/runs/$proto
        for s in $SEEDS; do
            out=models/runs/$proto/$arch-s$s
            # shellcheck disable=SC2086
            PYTHONPATH=python nice -n 15 $PY -m telehand_train.train --arch "$arch" $extra $COMMON $args \
                --seed "$s" --out "$out.safetensors" >"$out.log" 2>&1
        done
    done
}
if [[ ${1:-} == tuned-long ]]; then
    mkdir -p models/runs/tuned-long
    out=models/runs/tuned-long/attention_cnn-s2
    # (the later --threads and --max-seconds override COMMON's and TUNED's)
    # shellcheck disable=SC2086
    PYTHONPATH=python nice -n 10 $PY -m telehand_train.train --arch attention_cnn $COMMON $TUNED \
        --threads 2 --max-seconds "${LONG_S:-2400}" --seed 2 --out "$out.safetensors" >"$out.log" 2>&1
    echo done-training
    exit 0
fi
queue attention_cnn &
queue lstm &
wait
echo done-training
