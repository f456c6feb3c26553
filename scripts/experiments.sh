#!/usr/bin/env bash
# Regenerates every measured table of docs/experiments.md: simulate → sonarmap map → sonarmap evaluate,
# all into out/experiments/ (datasets in data/, maps in maps/, metrics JSON in eval/, tables.md).
#
#   scripts/experiments.sh [SONARMAP]        # default: build/bin/sonarmap
#   env: OUT (default out/experiments), QUICK=1 (reduced frame counts, for trying things out),
#        SKIP_FINE=1 (skip the 0.1 m bridge maps, the slowest part), NICE (default "nice -n 10").
#
# Every map uses the library defaults plus exactly the overrides in configs/experiments/*.yaml, so the
# tables follow the defaults of the tree the binary was built from. Existing outputs are reused
# (delete OUT to start over): each step is skipped when its output file exists.
set -euo pipefail
SRC="$(cd "$(dirname "$0")/.." && pwd)"
SM="${1:-$SRC/build/bin/sonarmap}"
OUT="${OUT:-$SRC/out/experiments}"
CFG="$SRC/configs/experiments"
NICE="${NICE:-nice -n 10}"
QUICK="${QUICK:-0}"
SKIP_FINE="${SKIP_FINE:-0}"
[ -x "$SM" ] || { echo "no sonarmap binary at $SM (build first: JOBS=2 bash scripts/build.sh)" >&2; exit 1; }
mkdir -p "$OUT/data" "$OUT/maps" "$OUT/eval"
LOG="$OUT/commands.log"
start=$(date +%s)

run() {  # logs and runs a command
  echo "$*" >>"$LOG"
  $NICE "$@"
}

simulate() {  # simulate SCENARIO DIR [extra args]
  local scenario="$1" dir="$2"; shift 2
  [ -f "$dir/dataset.yaml" ] || run "$SM" simulate "$scenario" -o "$dir" -q "$@" >/dev/null
}

mapit() {  # mapit DATASET NAME [CONFIG]: map with the defaults, or the defaults + CONFIG's overrides
  local ds="$1" name="$2" cfg=()
  [ $# -ge 3 ] && cfg=(-c "$3")
  local out="$OUT/maps/$name"
  [ -f "$out/run.json" ] && return 0
  # --no-voxels-csv: every observed voxel as text is GBs at 0.1 m, and the tables do not need it
  run "$SM" map "$ds" -o "$out" "${cfg[@]}" -q --no-voxels-csv >"$OUT/maps/$name.log"
}

evaluate() {  # evaluate MAPNAME DATASET TAG [evaluate options]
  local name="$1" ds="$2" tag="$3"; shift 3
  local json="$OUT/eval/$name.$tag.json"
  [ -f "$json" ] && return 0
  run "$SM" evaluate "$OUT/maps/$name" --ground-truth "$ds" --json "$json" "$@" >"$OUT/eval/$name.$tag.txt"
}

subset() {  # subset DATASET SENSOR NEWDIR: the same dataset with only SENSOR's frames
  local ds="$1" sensor="$2" dir="$3"
  [ -f "$dir/frames.csv" ] && return 0
  mkdir -p "$dir"
  cp "$ds/dataset.yaml" "$ds/poses.csv" "$dir/"
  ln -sfn "$ds/images" "$dir/images"
  ln -sfn "$ds/ground_truth" "$dir/ground_truth"
  awk -F, -v s="$sensor" 'NR == 1 || $2 == s' "$ds/frames.csv" >"$dir/frames.csv"
}

true_poses() {  # true_poses DATASET NEWDIR: the same dataset mapped with the true (drift-free) poses
  local ds="$1" dir="$2"
  [ -f "$dir/frames.csv" ] && return 0
  mkdir -p "$dir"
  cp "$ds/dataset.yaml" "$ds/frames.csv" "$dir/"
  cp "$ds/ground_truth/true_poses.csv" "$dir/poses.csv"
  ln -sfn "$ds/images" "$dir/images"
  ln -sfn "$ds/ground_truth" "$dir/ground_truth"
}

# ---------------------------------------------------------------- datasets
LAKE_FRAMES=(); BRIDGE_FRAMES=()
[ "$QUICK" = 1 ] && LAKE_FRAMES=(--frames 30) && BRIDGE_FRAMES=(--frames 31)
L1="$OUT/data/lakebed_seed1"; L2="$OUT/data/lakebed_seed2"; B1="$OUT/data/bridge_seed1"
simulate lakebed "$L1" --seed 1 "${LAKE_FRAMES[@]}"
simulate lakebed "$L2" --seed 2 "${LAKE_FRAMES[@]}"
simulate bridge "$B1" --seed 1 "${BRIDGE_FRAMES[@]}"
subset "$B1" horizontal "$OUT/data/bridge_horizontal"
subset "$B1" vertical "$OUT/data/bridge_vertical"
true_poses "$B1" "$OUT/data/bridge_true_poses"

# The objects on the lakebed floor (docs/simulator.md): cube at (12, −2.5), cage at (15, 2.5), chair at
# (18, −1). "Near the objects": their bounds inflated by 0.5 m horizontally, from 0.3 m below the floor
# to 0.5 m above the tallest (1 m).
NEAR_CUBE="10.8,-3.7,-0.3,13.2,-1.3,1.5"
NEAR_CAGE="13.9,1.4,-0.3,16.1,3.6,1.5"
NEAR_CHAIR="17.25,-1.72,-0.3,18.8,-0.28,1.5"

# ---------------------------------------------------------------- 1, 4, 5, 6: lakebed
lake_near() {  # the near-object evaluations of one map
  local name="$1" ds="$2"
  evaluate "$name" "$ds" cube --region "$NEAR_CUBE"
  evaluate "$name" "$ds" cage --region "$NEAR_CAGE"
  evaluate "$name" "$ds" chair --region "$NEAR_CHAIR"
}
# default = no carving + up_to_last_return compensation (ours); whole_fov = A's compensation;
# no_compensation = no carving without compensation; carving = A's carving model without compensation.
for spec in "default:" "source_a:lakebed_source_a.yaml" "whole_fov:lakebed_whole_fov.yaml" "carving:lakebed_carving.yaml" \
            "no_compensation:lakebed_no_compensation.yaml" "intensity:lakebed_intensity.yaml" "max:lakebed_max.yaml" \
            "attribution:lakebed_attribution.yaml" "max_attribution:lakebed_max_attribution.yaml"; do
  name="lakebed_${spec%%:*}"; cfgs=(); [ -n "${spec#*:}" ] && cfgs=("$CFG/${spec#*:}")
  mapit "$L1" "$name" "${cfgs[@]}"
  evaluate "$name" "$L1" all
  case "$name" in lakebed_default|lakebed_source_a|lakebed_whole_fov|lakebed_carving) lake_near "$name" "$L1" ;; esac
done
mapit "$L2" lakebed_seed2_default
evaluate lakebed_seed2_default "$L2" all
lake_near lakebed_seed2_default "$L2"
mapit "$L2" lakebed_seed2_whole_fov "$CFG/lakebed_whole_fov.yaml"
evaluate lakebed_seed2_whole_fov "$L2" all

# ---------------------------------------------------------------- 2, 3: bridge
# Open water (docs/experiments.md, from the scene): the gaps between pylons 3|4, 4|5 (the vehicle's) and
# 5|6, 1.1 m clear of the pylon surfaces, 1 m above the bed, up to 1 m below the surface; and the water
# above the berm crest along the vehicle's track (crest z = −5 at x = 53; the box starts 1 m above it).
OW=(--open-water "gap_3_4:61,-10.4,-8,63,-2.1,-1" --open-water "gap_4_5:61,2.1,-8,63,10.4,-1"
    --open-water "gap_5_6:61,14.6,-8,63,22.9,-1" --open-water "above_berm:47,3,-4,59,9.5,-1")
for vox in 1 0.5; do
  for sensors in both horizontal vertical; do
    ds="$B1"; [ "$sensors" != both ] && ds="$OUT/data/bridge_$sensors"
    name="bridge_${sensors}_${vox}m"
    mapit "$ds" "$name" "$CFG/bridge_${vox}m.yaml"
    evaluate "$name" "$ds" all "${OW[@]}"
  done
done
# The fusion-tuned bridge config (max combination, dP = 1.0)
for vox in 1 0.5; do
  for sensors in both horizontal vertical; do
    ds="$B1"; [ "$sensors" != both ] && ds="$OUT/data/bridge_$sensors"
    name="bridge_${sensors}_fused_${vox}m"
    mapit "$ds" "$name" "$CFG/bridge_fused_${vox}m.yaml"
    evaluate "$name" "$ds" all "${OW[@]}"
  done
done
mapit "$OUT/data/bridge_true_poses" bridge_both_true_poses_0.5m "$CFG/bridge_0.5m.yaml"
evaluate bridge_both_true_poses_0.5m "$OUT/data/bridge_true_poses" all "${OW[@]}"
# 0.1 m voxels at the full 60 m range (≈ 200 M observed voxels, ≈ 5.5 GB of RAM for the map): the
# defaults and the fusion config for both sonars, and the fusion config for the horizontal sonar alone.
if [ "$SKIP_FINE" != 1 ]; then
  mapit "$B1" bridge_both_0.1m "$CFG/bridge_0.1m.yaml"
  evaluate bridge_both_0.1m "$B1" all "${OW[@]}"
  for sensors in both horizontal; do
    ds="$B1"; [ "$sensors" != both ] && ds="$OUT/data/bridge_$sensors"
    mapit "$ds" "bridge_${sensors}_fused_0.1m" "$CFG/bridge_fused_0.1m.yaml"
    evaluate "bridge_${sensors}_fused_0.1m" "$ds" all "${OW[@]}"
  done
fi

# ---------------------------------------------------------------- tables
python3 - "$OUT" >"$OUT/tables.md" <<'PY'
import json, os, sys
out = sys.argv[1]
def load(name, tag="all"):
    p = os.path.join(out, "eval", f"{name}.{tag}.json")
    return json.load(open(p)) if os.path.exists(p) else None
def f(x, d=3):
    return "n/a" if x is None else f"{x:.{d}f}"
def runtime(name):
    p = os.path.join(out, "maps", name, "run.json")
    if not os.path.exists(p): return "n/a"
    j = json.load(open(p))
    t = j.get("timing", {}).get("total_s") or j.get("totals", {}).get("total_s")
    return f(t, 0) if isinstance(t, (int, float)) else "n/a"
print("## Lakebed (seed 1): free-space compensation and carving\n")
def near_objects(name):  # "surface precision / recall" of a map in each near-object region
    cells = []
    for tag in ["cube", "cage", "chair"]:
        b = load(name, tag)
        cells.append("n/a" if not b else f'{f(b["headline"]["surface_precision"])} / {f(b["headline"]["recall"])}')
    return cells
def head(a):  # the issue-9 headline cells (docs/evaluation.md)
    h = a["headline"]
    return (f'{f(h["phantom_rate"])} | {f(h["surface_precision"])} | {f(h["buried_fraction"])} | {f(h["recall"])} | '
            f'{h["objects_missed"]} / {h["objects_expected"]} | {h["false_objects"]} | {f(a["solid_inclusive"]["f1_solids_correct"])}')
print("| map | phantom rate | surface precision | buried | recall | objects missed / expected | false objects | F1 (solids correct) | occupied | cube SP / R | cage SP / R | chair SP / R |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for name in ["default", "source_a", "whole_fov", "no_compensation", "carving", "intensity", "max", "attribution", "max_attribution"]:
    n = "lakebed_" + name
    a = load(n)
    if not a: continue
    near = near_objects(n)
    print(f'| {name} | {head(a)} | {a["classes"]["occupied"]} | ' + " | ".join(near) + " |")
print("\n## Lakebed, second seed (simulator noise seed 2; defaults tuned on seed 1)\n")
print("| map | phantom rate | surface precision | buried | recall | objects missed / expected | false objects | F1 (solids correct) | cube SP / R | cage SP / R | chair SP / R |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for n in ["lakebed_seed2_default", "lakebed_seed2_whole_fov"]:
    a = load(n)
    if not a: continue
    near = near_objects(n)
    print(f'| {n} | {head(a)} | ' + " | ".join(near) + " |")
print("\n## Precision-recall sweep, default lakebed map (seed 1)\n")
a = load("lakebed_default")
if a:
    print("| threshold P | occupied | surface precision | phantom rate | recall |")
    print("|---|---|---|---|---|")
    for p in a["pr_curve"]["points"]:
        print(f'| {p["threshold"]:.2f} | {p["occupied"]} | {f(p["precision"])} | {f(p["phantom_rate"])} | {f(p["recall"])} |')
    pc = a["pr_curve"]
    print(f'\nArea under the curve: **{f(pc["area"])}** (recall span {f(pc["recall_min"])} … {f(pc["recall_max"])}).')
print("\n## Bridge: horizontal + vertical vs either alone; pylon localisation\n")
print("| voxel | sonars | pylons found / in view / all | false objects | mean error (m) | max error (m) | open water occupied | gaps 3/4, 4/5, 5/6 | above berm | phantom rate | recall |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for vox in ["1", "0.5", "0.1"]:
    for sensors in ["both", "horizontal", "vertical", "both_fused", "horizontal_fused", "vertical_fused", "both_true_poses"]:
        n = f"bridge_{sensors}_{vox}m"
        a = load(n)
        if not a: continue
        L = a["localisation"]; W = a["open_water"]; h = a["headline"]
        reg = {r["name"]: r for r in W["regions"]}
        gaps = ", ".join(f(reg[g]["fraction"]) if g in reg else "n/a" for g in ["gap_3_4", "gap_4_5", "gap_5_6"])
        berm = f(reg["above_berm"]["fraction"]) if "above_berm" in reg else "n/a"
        print(f'| {vox} m | {sensors} | {L["found"]} / {L["in_view"]} / {len(L["objects"])} | {len(L["false_objects"])} | {f(L["mean_error_m"])} | {f(L["max_error_m"])} | '
              f'{f(W["fraction"])} ({W["occupied"]}/{W["observed"]}) | {gaps} | {berm} | {f(h["phantom_rate"])} | {f(h["recall"])} |')
print("\n### Per-pylon horizontal error (m)\n")
names = None
rows = []
for vox in ["1", "0.5", "0.1"]:
    for sensors in ["both", "horizontal", "vertical", "both_fused", "horizontal_fused", "vertical_fused", "both_true_poses"]:
        a = load(f"bridge_{sensors}_{vox}m")
        if not a: continue
        objs = a["localisation"]["objects"]
        names = [o["name"] for o in objs]
        rows.append(f"| {vox} m | {sensors} | " + " | ".join(("not in view" if not o.get("in_view", True) else "missing") if not o["found"] else f(o["horizontal_error_m"], 2) for o in objs) + " |")
if names:
    print("| voxel | sonars | " + " | ".join(names) + " |")
    print("|---|---|" + "---|" * len(names))
    print("\n".join(rows))
print("\n## Map run times (s, wall clock, from run.json)\n")
for d in sorted(os.listdir(os.path.join(out, "maps"))):
    if os.path.isdir(os.path.join(out, "maps", d)):
        print(f"- {d}: {runtime(d)}")
PY
echo "done in $(( $(date +%s) - start )) s → $OUT/tables.md (commands in $LOG)"
