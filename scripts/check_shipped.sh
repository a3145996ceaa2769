#!/usr/bin/env bash
# Issue #51's bar, checked as a user would check it: drives of fresh simulator seeds (no model
# trained, validated or tested on them), replayed through `costmap_node replay` with each model,
# and what the node published scored against the truth (`costmap_train published`) over the
# observed cells within 15 m: of the city drives, the truly lethal and truly free cells
# published lethal and the free cells' median value; of the corner scenes, each case's cells
# published lethal. Per seed: four 60 s city drives of SEED, two 30 s drives of each corner
# scene of SEED+1, grids at 1 Hz (what the node publishes on a grid does not depend on the rate).
# MODELS (default the shipped one) are compared on the same drives, e.g. with the paper table's:
#
#     MODELS="models/shipped.safetensors out/eval/s11/scratch.safetensors" bash scripts/check_shipped.sh
#
# SEEDS="201 301" picks the seeds; results in OUT (out/check_shipped): per model NAME (its
# file's stem, so two models need two stems) NAME/city.md, NAME/corners.md and their JSON, and
# table.md with the models side by side. Drives and replays are kept and reused.
# NODE_PARAMS adds node parameters to every replay and TAG to every NAME, e.g. a lethal
# threshold other than the model file's:
#
#     NODE_PARAMS="threshold:=0.2" TAG=_t0.2 bash scripts/check_shipped.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --bin costmap_sim --bin costmap_node --bin costmap_train
bin=$PWD/target/release
out=${OUT:-out/check_shipped}
read -r -a models <<< "${MODELS:-models/shipped.safetensors}"
node_params=()
for p in ${NODE_PARAMS:-}; do node_params+=(-p "$p"); done
seeds=${SEEDS:-201 301}
for seed in $seeds; do
  d=$out/drives/s$seed
  if [ ! -f "$d/done" ]; then
    echo "== simulating seed $seed"
    rm -rf "$d"
    $bin/costmap_sim --grid-rate 1 --scene city --seed "$seed" --duration 60 --drivers 4 --out "$d/city"
    for scene in stairs bollards grass underpass slope; do
      $bin/costmap_sim --grid-rate 1 --scene $scene --seed $((seed + 1)) --duration 30 --drivers 2 --out "$d/corners"
    done
    touch "$d/done"
  fi
done
names=()
for model in "${models[@]}"; do
  name=$(basename "$model" .safetensors)${TAG:-}
  names+=("$name")
  model=$(realpath "$model")
  for kind in city corners; do
    echo "== $name: replaying the $kind drives"
    maps=() drives=()
    for seed in $seeds; do
      for bag in "$out/drives/s$seed/$kind"/*/; do
        bag=${bag%/}
        replayed=$out/$name/s$seed/$kind/$(basename "$bag")
        if [ ! -f "$replayed/metadata.yaml" ]; then
          rm -rf "$replayed"
          mkdir -p "$(dirname "$replayed")"
          $bin/costmap_node replay --bag "$bag" --out "$replayed" --ros-args -p "model:=$model" "${node_params[@]}" > /dev/null
        fi
        maps+=("$replayed") drives+=("$bag")
      done
    done
    $bin/costmap_train published --maps "${maps[@]}" --drives "${drives[@]}" --json "$out/$name/$kind.json" > "$out/$name/$kind.md"
  done
done
# The models side by side: issue #51's numbers, each a share of the observed cells within 15 m.
python3 - "$out" "${names[@]}" > "$out/table.md" <<'PY'
import json, sys
out, names = sys.argv[1], sys.argv[2:]
report = lambda name, kind: json.load(open(f'{out}/{name}/{kind}.json'))
share = lambda count: f"{100 * count['lethal'] / count['cells']:.1f} %" if count['cells'] else 'n/a'
median = lambda scored: 'n/a' if scored['free_median'] is None else str(scored['free_median'])
city = {n: report(n, 'city') for n in names}
corners = {n: report(n, 'corners')['total'] for n in names}
print('| observed cells within 15 m, fresh seeds | bar | ' + ' | '.join(names) + ' |')
print('|---|---|' + '---|' * len(names))
print('| city: truly lethal published lethal | >= 85 % | ' + ' | '.join(share(city[n]['total']['truly_lethal']) for n in names) + ' |')
print('| city: truly free published lethal | <= 5 % | ' + ' | '.join(share(city[n]['truly_free']) for n in names) + ' |')
print('| city: truly free, median value | <= 10 | ' + ' | '.join(median(city[n]) for n in names) + ' |')
bars = {'grass': '>= 80 %', 'bollard core': '>= 80 %'}
no_worse = "no worse than the paper table's"
for i, case in enumerate(corners[names[0]]['cases']):
    if case['inside']['cells'] == 0:
        continue
    truth = 'lethal' if case['lethal_truth'] else 'free'
    print(f"| {case['case']} ({truth}, {case['inside']['cells']} cells): published lethal | {bars.get(case['case'], no_worse)} | "
          + ' | '.join(share(corners[n]['cases'][i]['inside']) for n in names) + ' |')
print(f"\n{city[names[0]]['total']['maps']} city maps, {corners[names[0]]['maps']} corner maps.")
PY
cat "$out/table.md"
