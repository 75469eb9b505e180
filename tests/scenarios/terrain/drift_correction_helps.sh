#!/usr/bin/env bash
# Issue 12 item 4's before/after: the same drifting run (scene, seed, commands, sensors)
# with the map's drift correction and without it. Passes when the corrected run passes
# every criterion and has a smaller map error under the stance feet (RMS) and a smaller
# foothold height error against the scene (RMS) than the uncorrected one.
# usage: drift_correction_helps.sh STRIDE CORRECTED.yaml UNCORRECTED.yaml RESULTS_DIR
set -u
stride=$1 corrected=$2 uncorrected=$3 results=$4
"$stride" run "$corrected" --results "$results" --run ctest > /dev/null
"$stride" run "$uncorrected" --results "$results" --run ctest > /dev/null
python3 - "$results/$(basename "$corrected" .yaml)/ctest/metrics.json" \
          "$results/$(basename "$uncorrected" .yaml)/ctest/metrics.json" <<'PY'
import json, sys
def load(path):
    with open(path) as f:
        return json.load(f)
on, off = load(sys.argv[1]), load(sys.argv[2])
a, b = on["map_drift"], off["map_drift"]
assert a.get("correction") is True and b.get("correction") is False, "runs not labelled corrected / uncorrected"
failed = sorted(k for k, c in on["checks"].items() if not c["passed"])
t_on, t_off = on.get("reach_time_s"), off.get("reach_time_s")
for key in ("foot_map_error_rms_m", "foot_map_error_max_m", "foothold_height_error_rms_m",
            "foothold_height_error_max_m", "final_offset_m"):
    print(f"{key}: corrected {a[key]:.4f}, uncorrected {b[key]:.4f}")
print("goal reached at", t_on, "(corrected),", t_off, "(uncorrected)")
print("corrected run fails:", failed or "nothing", "| uncorrected run passed:", off["passed"])
ok = (not failed and a["foot_map_error_rms_m"] < b["foot_map_error_rms_m"]
      and a["foothold_height_error_rms_m"] < b["foothold_height_error_rms_m"])
sys.exit(0 if ok else 1)
PY
