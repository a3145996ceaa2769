#!/usr/bin/env bash
# The lethal threshold's recall on the validation drives (README, "threshold_recall"; E34, E35):
# each seed's pretrained model of `scripts/paper_table.sh` recalibrated at every recall on its
# training drives (weights unchanged), then what the node would publish on its validation
# drives and how many of their demonstrations step on a cell published lethal. Run
# paper_table.sh first, with the same TRAIN_PARAMS (e.g. params/alpha20.yaml for alpha 20).
# SEEDS, RECALLS and EVAL (the table's output folder, default out/eval) override the defaults.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --bin costmap_train
bin=target/release
out=${EVAL:-out/eval}
params=(--params params/train.yaml ${TRAIN_PARAMS:+--params "$TRAIN_PARAMS"})
seeds=${SEEDS:-11 21 31}
recalls=${RECALLS:-0.60 0.70 0.85}
for seed in $seeds; do
  s=$out/s$seed
  for r in $recalls; do
    m=$s/recall_$r/pretrained.safetensors
    mkdir -p "$(dirname $m)"
    cp $s/pretrained.safetensors $m
    $bin/costmap_train calibrate --model $m --bags $s/train --val-bags $s/val --recall $r "${params[@]}"
    $bin/costmap_train eval --model $m --bags $s/val --split all --json $s/recall_$r/eval_val.json
  done
done
# One row per recall: truly lethal / truly free published lethal, the free median value, the
# demonstrations stepping on a cell published lethal (and on a truly lethal one), per seed.
python3 - "$out" "$seeds" "$recalls" <<'PY'
import json, sys
out, seeds, recalls = sys.argv[1], sys.argv[2].split(), sys.argv[3].split()
print('| threshold_recall | ' + ' | '.join(f'seed {s}' for s in seeds) + ' |')
print('|---' * (len(seeds) + 1) + '|')
for r in recalls:
    cells = []
    for s in seeds:
        e = json.load(open(f'{out}/s{s}/recall_{r}/eval_val.json'))
        p, n = e['published'], e['n_demos']
        cells.append(f"{100 * p['lethal_of_truly_lethal']:.0f} / {100 * p['lethal_of_truly_free']:.1f} % / "
                     f"{p['median_of_truly_free']:.0f} / {100 * e['n_demos_crossing_lethal'] / n:.0f} % "
                     f"({100 * e['n_demos_on_truly_lethal'] / n:.0f} %)")
    print(f"| {r} | " + ' | '.join(cells) + ' |')
PY
