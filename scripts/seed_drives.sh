# Sourced by the evaluation scripts: the drives of one simulator seed, as the paper table
# makes them. simulate_seed DIR SEED CITY_SECONDS writes
#   DIR/train    thirteen CITY_SECONDS city drives of SEED (13 drivers) and three 80 s drives of
#                each corner-case scene of SEED+2;
#   DIR/val      two 50 s city drives of SEED+4 and one 50 s drive of each corner scene of SEED+5
#                (validation: places never trained on);
#   DIR/city     three 50 s city drives of SEED+3, held out;
#   DIR/corners  two 20 s drives of each corner scene of SEED+1, held out.
# Grids are recorded at 1 Hz (--grid-rate 1): training and evaluation take a sample a second,
# the same ones as from 10 Hz grids, at a tenth of the disk.
# The corner scenes run side by side, each scene's three sets in turn: a simulation runs its
# drivers in parallel, and one, two or three drivers leave a core idle.
simulate_seed() {
  local s=$1 seed=$2 city_seconds=$3 bin=${BIN:-target/release}
  $bin/costmap_sim --grid-rate 1 --scene city --seed "$seed" --duration "$city_seconds" --drivers 13 --out "$s/train"
  $bin/costmap_sim --grid-rate 1 --scene city --seed $((seed + 4)) --duration 50 --drivers 2 --out "$s/val"
  $bin/costmap_sim --grid-rate 1 --scene city --seed $((seed + 3)) --duration 50 --drivers 3 --out "$s/city"
  local pids=() scene
  for scene in stairs bollards grass underpass slope; do
    (
      $bin/costmap_sim --grid-rate 1 --scene $scene --seed $((seed + 2)) --duration 80 --drivers 3 --out "$s/train"
      $bin/costmap_sim --grid-rate 1 --scene $scene --seed $((seed + 5)) --duration 50 --drivers 1 --out "$s/val"
      $bin/costmap_sim --grid-rate 1 --scene $scene --seed $((seed + 1)) --duration 20 --drivers 2 --out "$s/corners"
    ) &
    pids+=($!)
  done
  local pid
  for pid in "${pids[@]}"; do wait "$pid"; done
}

# The drive folders of a seed simulated by simulate_seed (with its sample caches and its
# `simulated` mark): link_drives FROM DIR links them from FROM into DIR, for a series that reuses
# an earlier one's drives.
link_drives() {
  local from=$1 dir=$2 d
  mkdir -p "$dir"
  for d in city corners train val samples simulated; do ln -sfn "$from/$d" "$dir/$d"; done
}

# A training arm NAME=MODE[:LAYER[,LAYER...]]: parse_arm ARM PARAMS_DIR sets `name`, `mode` and
# `layers` (the --params arguments: PARAMS_DIR/train.yaml, then each layer, one under params/
# read from PARAMS_DIR instead).
parse_arm() {
  local arm=$1 params_dir=$2 spec l extra
  name=${arm%%=*} spec=${arm#*=}
  mode=${spec%%:*} layers=(--params "$params_dir/train.yaml")
  if [ "$spec" != "$mode" ]; then
    IFS=, read -ra extra <<< "${spec#*:}"
    for l in "${extra[@]}"; do layers+=(--params "${l/#params\//$params_dir/}"); done
  fi
}

# One build for a whole series: copy_build DIR builds the release binaries once and copies them,
# with params/, into DIR, so that a series runs one build and reads the parameters of that build
# while the tree moves on (a layer under params/ is then read from the copy). DIR/commit says
# which commit it was.
copy_build() {
  local bin=$1
  if [ ! -x "$bin/costmap_train" ]; then
    cargo build --release --bin costmap_sim --bin costmap_train
    mkdir -p "$bin"
    cp target/release/costmap_sim target/release/costmap_train "$bin/"
    cp -r params "$bin/params"
    git rev-parse --short HEAD > "$bin/commit"
    git diff --quiet HEAD -- src params || echo "(with uncommitted changes to src/ or params/)" >> "$bin/commit"
  fi
  [ -d "$bin/params" ] || { echo "$bin has no params/: copy the ones its build read there" >&2; exit 1; }
}
