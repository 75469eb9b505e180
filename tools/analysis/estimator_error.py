#!/usr/bin/env python3
"""The base state estimate of a run against the simulator's truth.

Reads <run>/sim_log.csv (truth, every control period) and <run>/controller_ticks.csv
(the estimator's base position / velocity est_p*, est_v* and yaw / pitch / roll, every
walking tick) and prints, over the window [--from, --to] (s of simulated time):
  - the estimate's drift: (p_est - p_true) at the end minus at the start of the window
    (the estimator's world frame is its own: only the change is meaningful), horizontal
    and vertical, also per metre walked (horizontal truth path length);
  - the yaw drift likewise, roll / pitch error RMS and max;
  - the base velocity error RMS (world frame) and its mean (bias).
Plain Python (no numpy). Usage:
  tools/analysis/estimator_error.py results/trot_forward_realistic/r1 --from 4 --to 22
"""
import argparse
import csv
import math


def quat_to_ypr(w, x, y, z):
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    return yaw, pitch, roll


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run")
    ap.add_argument("--from", dest="t0", type=float, default=4.0)
    ap.add_argument("--to", dest="t1", type=float, default=22.0)
    a = ap.parse_args()
    truth = {}
    with open(a.run + "/sim_log.csv") as f:
        for r in csv.DictReader(f):
            t = round(float(r["t"]), 4)
            truth[t] = r
    rows = []
    with open(a.run + "/controller_ticks.csv") as f:
        for r in csv.DictReader(f):
            t = round(float(r["t"]), 4)
            # the tick's state was published at the end of the period before it
            tt = min(truth, key=lambda k: abs(k - t)) if t not in truth else t
            if a.t0 <= t <= a.t1:
                rows.append((t, r, truth[tt]))
    if not rows:
        raise SystemExit("no ticks in the window")
    def err(r, g):
        pe = [float(r["est_p" + c]) for c in "xyz"]
        pt = [float(g["p" + c]) for c in "xyz"]
        ve = [float(r["est_v" + c]) for c in "xyz"]
        vt = [float(g["v" + c]) for c in "xyz"]
        yt, pt_, rt = quat_to_ypr(*[float(g[k]) for k in ("qw", "qx", "qy", "qz")])
        return ([pe[i] - pt[i] for i in range(3)], [ve[i] - vt[i] for i in range(3)],
                wrap(float(r["yaw"]) - yt), float(r["pitch"]) - pt_, float(r["roll"]) - rt, pt)
    e0 = err(rows[0][1], rows[0][2])
    e1 = err(rows[-1][1], rows[-1][2])
    path = 0.0
    prev = None
    sv = [0.0, 0.0, 0.0]
    mv = [0.0, 0.0, 0.0]
    rp2 = 0.0
    rp_max = 0.0
    for _, r, g in rows:
        e = err(r, g)
        if prev is not None:
            path += math.hypot(e[5][0] - prev[0], e[5][1] - prev[1])
        prev = e[5]
        for i in range(3):
            sv[i] += e[1][i] ** 2
            mv[i] += e[1][i]
        rp2 += e[3] ** 2 + e[4] ** 2
        rp_max = max(rp_max, abs(e[3]), abs(e[4]))
    n = len(rows)
    dp = [e1[0][i] - e0[0][i] for i in range(3)]
    dh = math.hypot(dp[0], dp[1])
    print(f"window {rows[0][0]:.3f} .. {rows[-1][0]:.3f} s, {n} ticks, truth path {path:.3f} m")
    print(f"position drift  dx {dp[0]:+.4f}  dy {dp[1]:+.4f}  dz {dp[2]:+.4f} m;"
          f" horizontal {dh:.4f} m = {100 * dh / max(path, 1e-9):.2f} % of the path")
    print(f"yaw drift       {math.degrees(wrap(e1[2] - e0[2])):+.3f} deg"
          f" ({math.degrees(wrap(e1[2] - e0[2])) / max(path, 1e-9):+.3f} deg/m)")
    print(f"roll/pitch err  rms {math.degrees(math.sqrt(rp2 / (2 * n))):.3f} deg, max {math.degrees(rp_max):.3f} deg")
    print("velocity err    rms " + " ".join(f"{math.sqrt(s / n):.4f}" for s in sv) +
          f" m/s (x y z), horizontal rms {math.sqrt((sv[0] + sv[1]) / n):.4f}; mean " +
          " ".join(f"{m / n:+.4f}" for m in mv))


if __name__ == "__main__":
    main()
