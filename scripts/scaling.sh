#!/usr/bin/env bash
# The scaling table (issue #54): each stage that makes or uses data, at 1x, 4x and 16x the
# data (city drives, drivers and drive length each doubling a step: 2 x 30 s, 4 x 60 s,
# 8 x 120 s, grids at 1 Hz as the evaluation scripts make them), with its time, throughput and
# the peak RSS of the process that ran it; the last column is the per-item cost at 16x over
# that at 1x (1.00: flat). One fixed 30 s validation drive serves every scale. SCALES="1 4"
# picks the points; OUT=DIR keeps the drives (default: a temporary folder).
#
#     bash scripts/scaling.sh [> table.md]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet --bin costmap_sim --bin costmap_train
bin=$PWD/target/release
out=${OUT:-$(mktemp -d)}
[ -n "${OUT:-}" ] || trap 'rm -rf "$out"' EXIT
scales=${SCALES:-1 4 16}

# timed LOG CMD...: runs CMD, its stderr into LOG; prints "seconds peak_MiB".
timed() {
  local log=$1
  shift
  /usr/bin/time -f "%e %M" -o "$log.time" "$@" > /dev/null 2> "$log"
  awk '{ printf "%s %.0f\n", $1, $2 / 1024 }' "$log.time"
}
# steps_of LOG PHASE SAMPLES: the seconds of the training steps of PHASE's first epoch in LOG
# (its samples/s; validation not counted).
steps_of() { grep -m1 -E "$2 epoch +1:" "$1" | sed -E 's/.*, ([0-9.]+) samples\/s\).*/\1/' | awk -v n="$3" '{ print n / $1 }'; }

[ -d "$out/val" ] || $bin/costmap_sim --grid-rate 1 --scene city --seed 99 --drivers 1 --duration 30 --out "$out/val" > /dev/null 2>&1
declare -A row
for scale in $scales; do
  case $scale in
    1) drivers=2 seconds=30 ;;
    4) drivers=4 seconds=60 ;;
    16) drivers=8 seconds=120 ;;
    *) echo "scale $scale: one of 1, 4, 16" >&2; exit 2 ;;
  esac
  d=$out/x$scale
  rm -rf "$d" && mkdir -p "$d"
  echo "== ${scale}x: $drivers city drives of $seconds s" >&2
  revolutions=$((drivers * seconds * 10))
  read -r secs mib < <(timed "$d/sim.log" $bin/costmap_sim --grid-rate 1 --scene city --seed 11 --drivers $drivers --duration $seconds --out "$d/train")
  row[sim,$scale]="$secs $revolutions $mib revolutions"

  train=($bin/costmap_train train --bags "$d/train" --val-bags "$out/val" --test-fraction 0 --cache "$d/cache" --seed 1 --epochs 1)
  read -r secs mib < <(timed "$d/scratch.log" "${train[@]}" --mode scratch --out "$d/scratch.safetensors")
  samples=$(grep -m1 -oE "train [0-9]+ drives / [0-9]+ samples" "$d/scratch.log" | awk '{ print $5 }')
  cache_secs=$(grep -m1 -E "sample caches built in" "$d/scratch.log" | sed -E 's/.* built in ([0-9.]+) s.*/\1/')
  row[cache,$scale]="$cache_secs $samples $mib samples"
  row[medirl,$scale]="$(steps_of "$d/scratch.log" medirl $samples) $samples $mib samples"
  read -r secs mib < <(timed "$d/pretrained.log" "${train[@]}" --mode pretrained --pretrain-epochs 1 --out "$d/pretrained.safetensors")
  row[pretrain,$scale]="$(steps_of "$d/pretrained.log" pretrain $samples) $samples $mib samples"
  read -r secs mib < <(timed "$d/eval.log" $bin/costmap_train eval --model "$d/scratch.safetensors" --bags "$d/train" --split all --json "$d/eval.json")
  row[eval,$scale]="$secs $samples $mib samples"
done

first=${scales%% *}
last=${scales##* }
header="| stage |"
rule="|---|"
for scale in $scales; do
  header+=" ${scale}x |"
  rule+="---|"
done
echo "$header per item, ${last}x / ${first}x |"
echo "$rule---|"
for stage in sim cache pretrain medirl eval; do
  case $stage in
    sim) name="simulation (costmap_sim, 2 cores)" ;;
    cache) name="sample-cache build" ;;
    pretrain) name="a pretraining epoch's steps" ;;
    medirl) name="a MEDIRL epoch's steps" ;;
    eval) name="eval (costmap_train eval, all samples)" ;;
  esac
  line="| $name |"
  for scale in $scales; do
    read -r secs items mib unit <<< "${row[$stage,$scale]}"
    line+=" $(awk -v s="$secs" -v n="$items" -v m="$mib" -v u="$unit" 'BEGIN { printf "%.1f s, %d %s (%.1f/s), %d MiB", s, n, u, n / s, m }') |"
  done
  read -r s1 n1 _ <<< "${row[$stage,$first]}"
  read -r s2 n2 _ <<< "${row[$stage,$last]}"
  echo "$line $(awk -v a="$s1" -v b="$n1" -v c="$s2" -v e="$n2" 'BEGIN { printf "%.2f", (c / e) / (a / b) }') |"
done
