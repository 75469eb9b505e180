"""Loads what one run folder (results/<scenario>/<run>/) holds into plain numpy arrays.

Every loader returns None when its file is absent, so the report draws what the run
logged; a file that exists but cannot be parsed raises ReportInputError naming it.
Columns are those written by sim/state_log.cc (sim_log.csv), controller/app/run_log.cc
(controller_ticks.csv, planner_*.csv, contact_events.csv, controller_timing.csv) and
controller/perception (map.csv).
"""
import json
import math
import os

import numpy as np
import yaml

LEGS = ("LF", "RF", "LH", "RH")
JOINTS = tuple(f"{leg}_{j}" for leg in LEGS for j in ("HAA", "HFE", "KFE"))
# sim/drive_model.h DriveParams::torque_limit, used when the scenario does not set one
DEFAULT_DRIVE_TORQUE_LIMIT_NM = 80.0


class ReportInputError(Exception):
    """A run folder or one of its files cannot be used; the message names the file."""


def read_csv(path, text_columns=()):
    """A CSV with a header row -> dict column name -> numpy array (None when absent).

    Columns in `text_columns` stay strings; the others are float (empty cells NaN).
    """
    if not os.path.exists(path):
        return None
    try:
        with open(path, encoding="utf-8") as f:
            header = f.readline().strip().split(",")
            rows = [line.rstrip("\n").split(",") for line in f if line.strip()]
    except OSError as e:
        raise ReportInputError(f"{path}: cannot read: {e}") from e
    if not header or header == [""]:
        raise ReportInputError(f"{path}: no header row")
    for i, row in enumerate(rows):
        if len(row) != len(header):
            raise ReportInputError(f"{path}:{i + 2}: {len(row)} fields, the header has {len(header)}")
    table = {}
    for c, name in enumerate(header):
        cells = [row[c] for row in rows]
        if name in text_columns:
            table[name] = np.array(cells, dtype=object)
        else:
            try:
                table[name] = np.array([float(x) if x != "" else math.nan for x in cells], dtype=float)
            except ValueError as e:
                raise ReportInputError(f"{path}: column '{name}' is not numeric: {e}") from e
    return table


def read_json(path):
    if not os.path.exists(path):
        return None
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        raise ReportInputError(f"{path}: not valid JSON: {e}") from e


def read_yaml(path):
    if not os.path.exists(path):
        return None
    try:
        with open(path, encoding="utf-8") as f:
            return yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        raise ReportInputError(f"{path}: not valid YAML: {e}") from e


def quaternion_to_ypr(qw, qx, qy, qz):
    """Unit quaternions (world <- base) -> yaw, pitch, roll [rad] (ZYX Euler angles)."""
    yaw = np.arctan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
    pitch = np.arcsin(np.clip(2 * (qw * qy - qz * qx), -1.0, 1.0))
    roll = np.arctan2(2 * (qw * qx + qy * qz), 1 - 2 * (qx * qx + qy * qy))
    return yaw, pitch, roll


def heading_frame_velocity(vx_world, vy_world, yaw):
    """World xy velocity -> (forward, lateral) velocity in the yaw-only heading frame."""
    c, s = np.cos(yaw), np.sin(yaw)
    return c * vx_world + s * vy_world, -s * vx_world + c * vy_world


def command_steps(commands, t_end):
    """The operator's command timeline (commands.yaml) -> (t, vx, vy, yaw_rate) step arrays.

    A `stand` command commands zero velocity. The last command holds until t_end.
    """
    if not commands:
        return None
    times, vx, vy, wz = [], [], [], []
    for c in sorted(commands, key=lambda c: float(c.get("t", 0.0))):
        v = c.get("velocity") or [0.0, 0.0, 0.0]
        walking = c.get("behavior") == "walk"
        times.append(float(c.get("t", 0.0)))
        vx.append(float(v[0]) if walking else 0.0)
        vy.append(float(v[1]) if walking else 0.0)
        wz.append(float(v[2]) if walking else 0.0)
    times.append(max(t_end, times[-1]))
    for series in (vx, vy, wz):
        series.append(series[-1])
    return tuple(np.array(a, dtype=float) for a in (times, vx, vy, wz))


def intervals(t, flags):
    """Samples (t, boolean flags) -> [(start, duration)] of the runs where the flag holds."""
    flags = np.asarray(flags, dtype=bool)
    if len(t) == 0:
        return []
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    edges = np.diff(np.concatenate(([0], flags.astype(int), [0])))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return [(float(t[s]), float(t[e] - t[s] + dt)) for s, e in zip(starts, ends)]


def map_grid(table):
    """map.csv rows (x, y, elevation, observed) -> (x_axis, y_axis, elevation[iy, ix]).

    Unobserved cells are NaN. The cells lie on a regular grid (the map's resolution).
    """
    xs, ys = np.unique(np.round(table["x"], 6)), np.unique(np.round(table["y"], 6))
    ix = np.searchsorted(xs, np.round(table["x"], 6))
    iy = np.searchsorted(ys, np.round(table["y"], 6))
    elevation = np.full((len(ys), len(xs)), np.nan)
    observed = table.get("observed")
    values = np.where(observed > 0.5, table["elevation"], np.nan) if observed is not None else table["elevation"]
    elevation[iy, ix] = values
    return xs, ys, elevation


def _config_value(root, relative_path, *keys):
    data = read_yaml(os.path.join(root, relative_path)) if root and relative_path else None
    for key in keys:
        if not isinstance(data, dict) or key not in data:
            return None
        data = data[key]
    return data


class RunData:
    """Everything one run folder holds that the report can draw (attributes None when absent)."""

    def __init__(self, run_dir):
        if not os.path.isdir(run_dir):
            raise ReportInputError(f"{run_dir}: no such run folder")
        self.dir = run_dir
        self.sim = read_csv(self.path("sim_log.csv"))
        if self.sim is None:
            raise ReportInputError(f"{run_dir}: no sim_log.csv: not a run folder, or the simulator never started")
        if len(self.sim["t"]) == 0:
            raise ReportInputError(f"{self.path('sim_log.csv')}: no samples")
        self.metrics = read_json(self.path("metrics.json"))
        self.controller_summary = read_json(self.path("controller_summary.json"))
        self.sim_summary = read_json(self.path("sim_summary.json"))
        self.run_record = read_json(self.path("run.json")) or {}
        self.scenario = read_yaml(self.path("scenario.yaml")) or {}
        commands = read_yaml(self.path("commands.yaml")) or {}
        self.commands = command_steps(commands.get("commands"), float(self.sim["t"][-1]))
        self.ticks = read_csv(self.path("controller_ticks.csv"))
        self.plan = read_csv(self.path("planner_plan.csv"))
        self.support = read_csv(self.path("planner_support.csv"))
        self.footholds = read_csv(self.path("planner_footholds.csv"),
                                  text_columns=("leg", "correction", "placement", "edge_switch"))
        self.contact_events = read_csv(self.path("contact_events.csv"), text_columns=("leg", "event"))
        self.timing = read_csv(self.path("controller_timing.csv"), text_columns=("kind",))
        self.map = read_csv(self.path("map.csv"))
        self.video = self.path("video.mp4") if os.path.exists(self.path("video.mp4")) else None
        # `stride video RUN_DIR`: the run filmed again with the controller's markers
        self.overlay_video = self.path("video_overlay.mp4") if os.path.exists(self.path("video_overlay.mp4")) else None
        self.map_layers = [name for name in ("map_elevation.png", "map_score.png", "map_normal_z.png",
                                             "map_binary_score.png") if os.path.exists(self.path(name))]

    def path(self, name):
        return os.path.join(self.dir, name)

    def controller_arg(self, flag):
        args = self.run_record.get("controller_args") or []
        return args[args.index(flag) + 1] if flag in args and args.index(flag) + 1 < len(args) else None

    def drive_torque_limit(self):
        """N m: the simulated drives' clip (scenario sim.drive.torque_limit, else the drive default)."""
        drive = ((self.scenario.get("sim") or {}).get("drive") or {})
        return float(drive.get("torque_limit", DEFAULT_DRIVE_TORQUE_LIMIT_NM))

    def kinematic_limits(self):
        """(d_min, d_max) [m] of the HAA-to-foot constraint (eq 4.22) from the run's motion config."""
        root, config = self.controller_arg("--root"), self.controller_arg("--config")
        if not root or not config:
            return None
        motion = _config_value(root, os.path.relpath(config, root) if os.path.isabs(config) else config,
                               "locomotion", "motion_config")
        if motion is None:
            return None
        d_min = _config_value(root, motion, "model", "d_min")
        d_max = _config_value(root, motion, "model", "d_max")
        if d_min is None or d_max is None:
            return None
        return float(d_min), float(d_max)

    def hip_foot_criterion(self):
        """The scenario's HFE-to-foot pass band [m] (criteria.hip_foot_distance_m), or None."""
        band = (self.scenario.get("criteria") or {}).get("hip_foot_distance_m")
        return (float(band[0]), float(band[1])) if band else None
