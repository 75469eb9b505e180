#!/usr/bin/env bash
# Item 8's fair comparison: the same terrain scenario (scene, seed, commands) with the map
# and blind (`stride run --blind`); passes when the perceptive run fails fewer criteria
# than the blind one, or both pass and the perceptive run reaches the goal no later.
# usage: map_beats_blind.sh STRIDE SCENARIO.yaml RESULTS_DIR
set -u
stride=$1 scenario=$2 results=$3
"$stride" run "$scenario" --results "$results" --run map > /dev/null
"$stride" run "$scenario" --results "$results" --run blind --blind > /dev/null
name=$(basename "$scenario" .yaml)
python3 - "$results/$name/map/metrics.json" "$results/$name/blind/metrics.json" <<'PY'
import json, sys
def load(path):
    with open(path) as f:
        m = json.load(f)
    failed = sorted(k for k, c in m["checks"].items() if not c["passed"])
    return m, failed
mapped, map_failed = load(sys.argv[1])
blind, blind_failed = load(sys.argv[2])
assert blind.get("blind") is True and mapped.get("blind") is False, "runs not labelled map / blind"
print("map fails:", map_failed or "nothing", "| blind fails:", blind_failed or "nothing")
if len(map_failed) < len(blind_failed):
    sys.exit(0)
if not map_failed and not blind_failed:
    t_map, t_blind = mapped.get("reach_time_s"), blind.get("reach_time_s")
    print("both pass; goal reached at", t_map, "(map) and", t_blind, "(blind)")
    sys.exit(0 if t_map is not None and (t_blind is None or t_map <= t_blind + 1e-9) else 1)
sys.exit(1)
PY
