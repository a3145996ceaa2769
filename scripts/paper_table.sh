#!/usr/bin/env bash
# The paper's comparison on simulator data: ten 40 s city drives (seed 11) to train on and
# test, two 30 s drives of each corner-case scene (seed 11) for the corner-case table; the
# manual prior, a scratch model and a pretrained model, evaluated side by side.
# About 25 minutes on 2 cores. Results in out/eval/report_city and out/eval/report_corners.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --bin costmap_sim --bin costmap_train
bin=target/release
out=out/eval
rm -rf "$out"
start=$(date +%s)
$bin/costmap_sim --scene city --seed 11 --duration 40 --drivers 10 --out $out/city
for scene in stairs bollards grass underpass slope; do
  $bin/costmap_sim --scene $scene --seed 11 --duration 30 --drivers 2 --out $out/corners
done
$bin/costmap_train train --mode scratch --bags $out/city --out $out/scratch.safetensors --epochs 6
$bin/costmap_train train --mode pretrained --bags $out/city --out $out/pretrained.safetensors --epochs 6 --pretrain-epochs 3
models=manual,$out/scratch.safetensors,$out/pretrained.safetensors
$bin/costmap_train report --models $models --bags $out/city --out $out/report_city
$bin/costmap_train report --split all --models $models --bags $out/corners --out $out/report_corners
echo "done in $(( $(date +%s) - start )) s"
