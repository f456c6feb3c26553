#!/usr/bin/env bash
# Source A's tensor chain (the defaults) against source B's learned chain (model.kind learned) on a
# built-in scenario, as in docs/learned_models.md: the learned model is calibrated on simulated
# background frames (the scenario with its floor and objects removed, seed 3) and on frames of the
# scenario from another seed (2); both chains map the test frames (seed 1) and `sonarmap evaluate`
# scores them. Usage: scripts/learned_vs_tensor.sh SONARMAP SCENARIO FRAMES VOXEL_M WORK_DIR [CELL]
set -euo pipefail
BIN="$1"; SCENARIO="$2"; FRAMES="$3"; VOXEL="$4"; WORK="$5"; CELL="${6:-8,8}"
mkdir -p "$WORK" && cd "$WORK"
"$BIN" simulate "$SCENARIO" --print-scenario > scenario.yaml
python3 - <<'PY'
import yaml
s = yaml.safe_load(open("scenario.yaml"))
s["scene"].pop("floor", None)
s["scene"]["objects"] = []
s["name"] += "_background"
yaml.safe_dump(s, open("background.yaml", "w"), sort_keys=False)
PY
"$BIN" simulate "$SCENARIO" -o test --frames "$FRAMES" --seed 1 -q
"$BIN" simulate "$SCENARIO" -o train --frames "$FRAMES" --seed 2 -q
"$BIN" simulate background.yaml -o background --frames "$FRAMES" --seed 3 -q
sensors=$(ls test/images)
{
  echo "map: {voxel_size_m: $VOXEL}"
  echo "fusion: {mode: per_sensor_layers}"
  echo "sensors:"
  for s in $sensors; do
    "$BIN" calibrate --noise "background/images/$s" --objects "train/images/$s" -o "model_$s.json" --cell "$CELL" >/dev/null
    echo "  $s: {model: {kind: learned, learned_model_file: model_$s.json}}"
  done
} > learned.yaml
echo "map: {voxel_size_m: $VOXEL}" > tensor.yaml
for chain in tensor learned; do
  "$BIN" map test -o "map_$chain" -c "$chain.yaml" -q
  "$BIN" evaluate "map_$chain" --ground-truth test -q --json "eval_$chain.json" | tee "eval_$chain.txt"
done
