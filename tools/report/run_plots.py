"""The plots of a run report, one function per figure.

Each function takes a run_data.RunData (and the output folder), draws one figure with
matplotlib's Agg backend, saves it as <out_dir>/<name>.png and returns a Figure record
(file name, title, caption), or None when the run did not log what the figure needs.
ALL_PLOTS lists them in page order.
"""
import os
from dataclasses import dataclass

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend is chosen first)
import numpy as np  # noqa: E402

from run_data import JOINTS, LEGS, heading_frame_velocity, intervals, map_grid, quaternion_to_ypr  # noqa: E402

DPI = 80
LEG_COLORS = {"LF": "tab:blue", "RF": "tab:orange", "LH": "tab:green", "RH": "tab:red"}


@dataclass
class Figure:
    file: str
    title: str
    caption: str


def _save(fig, out_dir, name, title, caption):
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, name + ".png"), dpi=DPI)
    plt.close(fig)
    return Figure(name + ".png", title, caption)


def _command_step(ax, commands, column, label="command"):
    if commands is not None:
        ax.step(commands[0], commands[column], where="post", color="k", ls="--", lw=1.2, label=label)


def plot_base_motion(run, out_dir):
    """Base xy position and heading-frame velocity / yaw rate against the operator command."""
    s = run.sim
    yaw, _, _ = quaternion_to_ypr(s["qw"], s["qx"], s["qy"], s["qz"])
    v_forward, v_lateral = heading_frame_velocity(s["vx"], s["vy"], yaw)
    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5))
    ax = axes[0, 0]
    ax.plot(s["t"], s["px"], label="x")
    ax.plot(s["t"], s["py"], label="y")
    ax.set(xlabel="t [s]", ylabel="base position [m]", title="base position (world)")
    ax.legend()
    ax = axes[0, 1]
    ax.plot(s["px"], s["py"], color="tab:purple")
    ax.plot(s["px"][:1], s["py"][:1], "go", label="start")
    ax.plot(s["px"][-1:], s["py"][-1:], "rs", label="end")
    ax.set(xlabel="x [m]", ylabel="y [m]", title="base path (top view)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend()
    for ax, values, column, name in ((axes[1, 0], (v_forward, v_lateral), (1, 2), "velocity [m/s]"),
                                     (axes[1, 1], (s["wz"],), (3,), "yaw rate [rad/s]")):
        labels = ("forward", "lateral") if len(values) == 2 else ("yaw rate",)
        for v, c, label in zip(values, column, labels):
            line, = ax.plot(s["t"], v, lw=0.8, label=f"{label} (measured)")
            if run.commands is not None:
                ax.step(run.commands[0], run.commands[c], where="post", color=line.get_color(), ls="--",
                        lw=1.5, label=f"{label} command")
        ax.set(xlabel="t [s]", ylabel=name, title=name.split(" [")[0] + " vs command (heading frame)")
        ax.legend(fontsize=8)
    return _save(fig, out_dir, "base_motion", "Base position and velocity vs the command",
                 "Ground truth of the simulator (sim_log.csv) against the operator's command timeline "
                 "(commands.yaml); velocities in the yaw-only heading frame.")


def plot_base_pose(run, out_dir):
    """Base height, roll, pitch, yaw against the controller's references (controller_ticks.csv)."""
    s, k = run.sim, run.ticks
    yaw, pitch, roll = quaternion_to_ypr(s["qw"], s["qx"], s["qy"], s["qz"])
    fig, axes = plt.subplots(4, 1, figsize=(11, 9), sharex=True)
    rows = (("height [m]", s["pz"], "com_z", "com_ref_z", 1.0),
            ("roll [deg]", roll, "roll", "roll_ref", 180 / np.pi),
            ("pitch [deg]", pitch, "pitch", "pitch_ref", 180 / np.pi),
            ("yaw [deg]", yaw, "yaw", "yaw_ref", 180 / np.pi))
    for ax, (label, truth, measured, reference, scale) in zip(axes, rows):
        if label.startswith("height"):
            ax.plot(s["t"], truth, lw=0.8, color="0.5", label="base z (ground truth)")
        else:
            ax.plot(s["t"], truth * scale, lw=0.8, color="0.5", label="ground truth")
        if k is not None:
            name = "CoM z" if label.startswith("height") else label.split(" ")[0]
            ax.plot(k["t"], k[measured] * scale, lw=0.9, label=f"{name} (estimated)")
            ax.plot(k["t"], k[reference] * scale, "--", lw=1.2, label=f"{name} reference")
        ax.set_ylabel(label)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title("base height and orientation vs references")
    caption = "Ground truth (sim_log.csv)"
    caption += (" and the controller's estimate and reference (controller_ticks.csv)." if k is not None
                else "; the run logged no controller references (no controller_ticks.csv).")
    return _save(fig, out_dir, "base_pose", "Base height, roll, pitch, yaw vs references", caption)


def _executed_plan(plan, support):
    """Per planner cycle the samples before the next cycle started: the plan that was followed."""
    starts = np.unique(plan["t"])
    keep = np.zeros(len(plan["t"]), dtype=bool)
    for i, t0 in enumerate(starts):
        horizon = starts[i + 1] - t0 if i + 1 < len(starts) else np.inf
        keep |= (plan["t"] == t0) & (plan["tau"] < horizon)
    return plan["t"][keep] + plan["tau"][keep], keep


def _support_polygon(support, row):
    feet = [(support[f"{leg}_x"][row], support[f"{leg}_y"][row]) for leg in LEGS if support[f"{leg}_stance"][row] > 0.5]
    if len(feet) < 3:
        return np.array(feet)
    points = np.array(feet)
    center = points.mean(axis=0)
    order = np.argsort(np.arctan2(points[:, 1] - center[1], points[:, 0] - center[0]))
    return points[order]


def _walking_cycle(plan):
    """The planner cycle to show in the top view: the one in the middle of the logged cycles."""
    starts = np.unique(plan["t"])
    return starts[len(starts) // 2]


def plot_plan_top_view(run, out_dir):
    """One planner cycle's CoM and ZMP over the horizon with its support polygons (Fig 6.5)."""
    if run.plan is None or run.support is None or len(run.plan["t"]) == 0:
        return None
    p, sp = run.plan, run.support
    t0 = _walking_cycle(p)
    fig, ax = plt.subplots(figsize=(8, 6.5))
    rows = np.flatnonzero(sp["t"] == t0)
    cmap = plt.get_cmap("viridis", max(len(rows), 1))
    for i, row in enumerate(rows):
        poly = _support_polygon(sp, row)
        label = f"support {sp['t_start'][row]:.2f}-{sp['t_start'][row] + sp['duration'][row]:.2f} s"
        if len(poly) >= 3:
            ax.fill(poly[:, 0], poly[:, 1], alpha=0.15, color=cmap(i), label=label)
            ax.plot(np.append(poly[:, 0], poly[0, 0]), np.append(poly[:, 1], poly[0, 1]), color=cmap(i), lw=1)
        elif len(poly) == 2:
            ax.plot(poly[:, 0], poly[:, 1], color=cmap(i), lw=3, alpha=0.6, label=label)
    sel = p["t"] == t0
    ax.plot(p["com_x"][sel], p["com_y"][sel], "o-", color="tab:blue", ms=3, label="planned CoM")
    ax.plot(p["zmp_x"][sel], p["zmp_y"][sel], "s-", color="tab:red", ms=3, label="planned ZMP")
    ax.set(xlabel="x [m]", ylabel="y [m]", title=f"motion plan of the cycle at t = {t0:.2f} s (top view)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=7, loc="best")
    return _save(fig, out_dir, "plan_top_view", "Planned CoM and ZMP vs the support polygons (top view)",
                 f"The SQP plan computed at t = {t0:.2f} s over its horizon (planner_plan.csv) and the support "
                 "polygons of its contact phases (planner_support.csv), as thesis Fig 6.5.")


def plot_plan_over_time(run, out_dir):
    """Followed plan CoM / ZMP x and y over time within the support polygon's extent (Fig 6.6)."""
    if run.plan is None or run.support is None or len(run.plan["t"]) == 0:
        return None
    p, sp = run.plan, run.support
    t_plan, keep = _executed_plan(p, sp)
    first = np.flatnonzero(sp["t_start"] == 0.0)  # the phase each cycle starts in
    lo = {a: [] for a in "xy"}
    hi = {a: [] for a in "xy"}
    for row in first:
        poly = _support_polygon(sp, row)
        for j, a in enumerate("xy"):
            lo[a].append(poly[:, j].min() if len(poly) else np.nan)
            hi[a].append(poly[:, j].max() if len(poly) else np.nan)
    fig, axes = plt.subplots(2, 1, figsize=(11, 6.5), sharex=True)
    for ax, a in zip(axes, "xy"):
        ax.fill_between(sp["t"][first], lo[a], hi[a], step="post", color="0.85", label="support polygon extent")
        ax.plot(t_plan, p[f"com_{a}"][keep], lw=1.0, label="planned CoM")
        ax.plot(t_plan, p[f"zmp_{a}"][keep], lw=1.0, label="planned ZMP")
        if run.ticks is not None:
            ax.plot(run.ticks["t"], run.ticks[f"com_{a}"], lw=0.8, ls=":", color="k", label="CoM (estimated)")
        ax.set_ylabel(f"{a} [m]")
        ax.legend(fontsize=8, loc="upper left")
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title("followed motion plan vs the support polygon")
    return _save(fig, out_dir, "plan_over_time", "Planned CoM and ZMP over time vs the support polygons",
                 "Each planner cycle's plan until the next cycle replaced it; grey: the x / y extent of the "
                 "support polygon the cycle started in (thesis Fig 6.6).")


def plot_hip_foot(run, out_dir):
    """HAA-to-foot distance per leg against the planner's kinematic limits d_min, d_max (Fig 6.7)."""
    k = run.ticks
    if k is None:
        return None
    limits = run.kinematic_limits()
    fig, axes = plt.subplots(4, 1, figsize=(11, 8), sharex=True)
    for ax, leg in zip(axes, LEGS):
        for start, length in intervals(k["t"], k[f"{leg}_stance"] > 0.5):
            ax.axvspan(start, start + length, color="0.92", lw=0)
        ax.plot(k["t"], k[f"{leg}_reach_foot"], color=LEG_COLORS[leg], lw=0.9, label=f"{leg} |p_reach - p_foot|")
        if limits:
            for d, name in zip(limits, ("d_min", "d_max")):
                ax.axhline(d, color="k", ls="--", lw=1)
                ax.text(k["t"][0], d, f" {name} {d:.2f}", va="bottom", fontsize=7)
        ax.set_ylabel("[m]")
        ax.legend(fontsize=8, loc="upper right")
    axes[0].set_title("hip (reach centre: HAA axis level with HFE) to foot distance per leg; grey: planned stance")
    axes[-1].set_xlabel("t [s]")
    where = "the motion optimizer's config" if limits else "(limits not found in the run's configuration)"
    return _save(fig, out_dir, "hip_foot", "Hip-to-foot distance per leg vs kinematic limits",
                 f"controller_ticks.csv; dashed: d_min / d_max of eq 4.22 from {where} (thesis Fig 6.7).")


def plot_joint_torques(run, out_dir):
    """Measured joint torques against the simulated drives' torque limit."""
    s = run.sim
    limit = run.drive_torque_limit()
    fig, axes = plt.subplots(4, 3, figsize=(12, 9), sharex=True, sharey=True)
    for ax, joint in zip(axes.flat, JOINTS):
        tau = s[f"tau_{joint}"]
        ax.plot(s["t"], tau, lw=0.6, color=LEG_COLORS[joint[:2]])
        ax.axhline(limit, color="r", ls="--", lw=1)
        ax.axhline(-limit, color="r", ls="--", lw=1)
        ax.set_title(f"{joint}  max |tau| {np.nanmax(np.abs(tau)):.1f} N m", fontsize=9)
    for ax in axes[:, 0]:
        ax.set_ylabel("tau [N m]")
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    return _save(fig, out_dir, "joint_torques", "Joint torques vs drive limits",
                 f"sim_log.csv; red dashed: the drives' torque limit +-{limit:g} N m.")


def plot_contact_timeline(run, out_dir):
    """Per leg: planned stance, estimated contact and simulated contact as bars over time."""
    s, k = run.sim, run.ticks
    fig, ax = plt.subplots(figsize=(11, 4.5))
    rows, labels = [], []
    for i, leg in enumerate(LEGS):
        base = (3 - i) * 4
        tracks = [("simulated contact", s["t"], s[f"contact_{leg}"] > 0.5, "0.4")]
        if k is not None:
            tracks.insert(0, ("planned stance", k["t"], k[f"{leg}_stance"] > 0.5, LEG_COLORS[leg]))
            estimated = k[f"{leg}_contact"]
            if np.any(np.isfinite(estimated)):
                tracks.insert(1, ("estimated contact", k["t"], estimated > 0.5, "tab:purple"))
        for j, (name, t, flags, color) in enumerate(tracks):
            y = base + 2.6 - j * 0.9
            ax.broken_barh(intervals(t, flags), (y, 0.7), color=color)
            rows.append(y + 0.35)
            labels.append(f"{leg} {name}")
    ax.set_yticks(rows, labels, fontsize=7)
    ax.set(xlabel="t [s]", title="contact timeline per leg")
    ax.set_xlim(s["t"][0], s["t"][-1])
    return _save(fig, out_dir, "contact_timeline", "Contact timeline per leg (planned vs estimated)",
                 "Planned stance and estimated contact from controller_ticks.csv (where logged), simulated "
                 "foot contact from sim_log.csv.")


def plot_timing(run, out_dir):
    """Histograms of the controller tick, WBC and planner cycle wall times (controller_timing.csv)."""
    tm = run.timing
    if tm is None or len(tm["kind"]) == 0:
        return None
    kinds = [(kind, unit, scale) for kind, unit, scale in (("tick", "us", 1.0), ("wbc", "us", 1.0),
                                                          ("planner_cycle", "ms", 1e-3))
             if np.any(tm["kind"] == kind)]
    fig, axes = plt.subplots(1, len(kinds), figsize=(4 * len(kinds), 3.5), squeeze=False)
    for ax, (kind, unit, scale) in zip(axes[0], kinds):
        values = tm["duration_us"][tm["kind"] == kind] * scale
        ax.hist(values, bins=60, color="tab:blue", log=True)
        median, p99 = np.median(values), np.percentile(values, 99)
        ax.axvline(median, color="k", ls="--", lw=1)
        ax.set(xlabel=f"{kind.replace('_', ' ')} [{unit}]", ylabel="count",
               title=f"median {median:.3g}, p99 {p99:.3g}, max {values.max():.3g} {unit}")
        ax.title.set_fontsize(9)
    return _save(fig, out_dir, "timing", "Controller tick and planner cycle times",
                 "Wall-clock durations from controller_timing.csv (log scale). A lock-step run on a shared "
                 "machine measures the machine as much as the controller.")


def final_foothold_plans(footholds, events):
    """Indices of the planner_footholds.csv rows that decided each step: per touch-down in
    contact_events.csv the leg's last plan before it (all rows when no touch-down is logged)."""
    if events is None or len(events["t"]) == 0:
        return np.arange(len(footholds["t"]))
    chosen = []
    for t, leg, event in zip(events["t"], events["leg"], events["event"]):
        if "touchdown" not in event or event == "missed_touchdown":
            continue
        rows = np.flatnonzero((footholds["leg"] == leg) & (footholds["t"] <= t))
        if len(rows):
            chosen.append(rows[-1])
    return np.array(sorted(set(chosen)), dtype=int)


def plot_footholds_on_map(run, out_dir):
    """Footholds over the elevation map: LIP, corrected, QP, target, touch-down (Fig 6.3)."""
    f, ev = run.footholds, run.contact_events
    if f is None or len(f["t"]) == 0:
        return None
    fig, ax = plt.subplots(figsize=(10, 7))
    if run.map is not None and len(run.map["x"]):
        xs, ys, elevation = map_grid(run.map)
        res = float(np.median(np.diff(xs))) if len(xs) > 1 else 0.02
        image = ax.imshow(elevation, origin="lower", cmap="terrain", interpolation="nearest",
                          extent=(xs[0] - res / 2, xs[-1] + res / 2, ys[0] - res / 2, ys[-1] + res / 2))
        fig.colorbar(image, ax=ax, label="elevation [m] (map at the end of the run)", shrink=0.8)
    idx = final_foothold_plans(f, ev)
    ax.plot(f["lip_x"][idx], f["lip_y"][idx], "o", mfc="none", mec="k", ms=6, label="LIP (eq 3.3)")
    ax.plot(f["corrected_x"][idx], f["corrected_y"][idx], "^", mfc="none", mec="tab:orange", ms=6,
            label="corrected (eq 3.5/eq 3.6)")
    ax.plot(f["qp_x"][idx], f["qp_y"][idx], "x", color="tab:blue", ms=6, label="QP (eq 3.7)")
    ax.plot(f["target_x"][idx], f["target_y"][idx], "+", color="tab:red", ms=8, label="target on the map")
    if ev is not None and len(ev["t"]):
        td = np.array(["touchdown" in e for e in ev["event"]])
        ax.plot(ev["foot_x"][td], ev["foot_y"][td], ".", color="m", ms=5, label="touch-down (measured)")
    ax.set(xlabel="x [m]", ylabel="y [m]", title="footholds over the elevation map")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=8, loc="upper left")
    caption = ("planner_footholds.csv: the leg's last plan before each touch-down; contact_events.csv: where the "
               "foot landed"
               + ("; background: map.csv elevation (unobserved cells blank)." if run.map is not None else
                  "; the run has no map (no depth camera)."))
    return _save(fig, out_dir, "footholds_map", "Footholds over the elevation map (LIP vs corrected vs QP)",
                 caption)


ALL_PLOTS = (plot_base_motion, plot_base_pose, plot_plan_top_view, plot_plan_over_time, plot_hip_foot,
             plot_joint_torques, plot_contact_timeline, plot_footholds_on_map, plot_timing)
