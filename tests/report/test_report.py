"""Unit tests of tools/report: the data helpers, and the run and sweep reports written
from small synthetic folders generated here (deterministic: no random numbers)."""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "report"))

import run_data  # noqa: E402
import run_plots  # noqa: E402
import stride_report  # noqa: E402
from run_data import JOINTS, LEGS, ReportInputError  # noqa: E402
from run_report import write_run_report  # noqa: E402
from summary_report import SCORED, sweep_series, write_summary_report  # noqa: E402


def write_sim_log(path, n=200, dt=0.0025, rows_override=None):
    """A sim_log.csv with sim/state_log.cc's columns: the base moves forward at 0.2 m/s."""
    header = ["t", "px", "py", "pz", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz"]
    header += [f"q_{j}" for j in JOINTS] + [f"qd_{j}" for j in JOINTS] + [f"tau_{j}" for j in JOINTS]
    header += [f"contact_{leg}" for leg in LEGS] + [f"fn_{leg}" for leg in LEGS]
    header += ["body_contact", "command_seq", "command_age", "watchdog_joints", "controller_lost"]
    with open(path, "w") as f:
        f.write(",".join(header) + "\n")
        for i in range(n):
            t = (i + 1) * dt
            row = [t, 0.2 * t, 0.0, 0.55, 1, 0, 0, 0, 0.2, 0, 0, 0, 0, 0] + [0.1] * 24
            row += [10.0 * math.sin(t + k) for k in range(12)]
            row += [1 if (i // 40 + leg) % 2 == 0 else 0 for leg in range(4)] + [100.0] * 4 + [0, i, 0.0025, 0, 0]
            f.write(",".join(str(v) for v in row) + "\n")


def write_run_folder(folder, with_metrics=True):
    os.makedirs(folder, exist_ok=True)
    write_sim_log(os.path.join(folder, "sim_log.csv"))
    with open(os.path.join(folder, "commands.yaml"), "w") as f:
        f.write("commands:\n  - {t: 0, behavior: stand}\n  - {t: 0.2, behavior: walk, gait: trot, "
                "velocity: [0.2, 0, 0]}\n")
    if with_metrics:
        metrics = {"scenario": "synthetic", "passed": False, "simulated_s": 0.5, "wall_time_s": 0.4,
                   "real_time_factor": 1.25, "problem": "",
                   "checks": {"min_base_height": {"value": 0.55, "limit": 0.35, "passed": True},
                              "max_tilt_deg_after_settle": {"value": 20.0, "limit": 15.0, "passed": False}}}
        with open(os.path.join(folder, "metrics.json"), "w") as f:
            json.dump(metrics, f)


class DataHelpers(unittest.TestCase):
    def test_intervals_of_flag_runs(self):
        t = np.arange(8) * 0.5
        flags = [0, 1, 1, 0, 0, 1, 1, 1]
        self.assertEqual(run_data.intervals(t, flags), [(0.5, 1.0), (2.5, 1.5)])
        self.assertEqual(run_data.intervals(t, [0] * 8), [])

    def test_command_steps_stand_commands_zero_velocity(self):
        steps = run_data.command_steps([{"t": 4, "behavior": "walk", "velocity": [0.3, 0.1, 0.2]},
                                        {"t": 0, "behavior": "stand", "velocity": [0.5, 0.5, 0.5]},
                                        {"t": 9, "behavior": "stand"}], t_end=12.0)
        t, vx, vy, wz = steps
        np.testing.assert_allclose(t, [0, 4, 9, 12])
        np.testing.assert_allclose(vx, [0, 0.3, 0, 0])
        np.testing.assert_allclose(vy, [0, 0.1, 0, 0])
        np.testing.assert_allclose(wz, [0, 0.2, 0, 0])
        self.assertIsNone(run_data.command_steps([], 1.0))

    def test_quaternion_to_ypr(self):
        half = math.radians(90) / 2
        yaw, pitch, roll = run_data.quaternion_to_ypr(np.cos(half), 0.0, 0.0, np.sin(half))
        self.assertAlmostEqual(float(yaw), math.pi / 2)
        self.assertAlmostEqual(float(pitch), 0.0)
        yaw, pitch, roll = run_data.quaternion_to_ypr(np.cos(0.1), 0.0, np.sin(0.1), 0.0)
        self.assertAlmostEqual(float(pitch), 0.2)

    def test_heading_frame_velocity(self):
        forward, lateral = run_data.heading_frame_velocity(np.array([0.0]), np.array([1.0]), np.array([math.pi / 2]))
        self.assertAlmostEqual(float(forward[0]), 1.0)
        self.assertAlmostEqual(float(lateral[0]), 0.0)

    def test_map_grid_blanks_unobserved_cells(self):
        table = {"x": np.array([0.0, 0.1, 0.2, 0.0, 0.1, 0.2]), "y": np.array([0, 0, 0, 0.1, 0.1, 0.1]),
                 "elevation": np.array([1, 2, 3, 4, 5, 6.0]), "observed": np.array([1, 1, 1, 1, 0, 1.0])}
        xs, ys, elevation = run_data.map_grid(table)
        self.assertEqual(elevation.shape, (2, 3))
        self.assertEqual(elevation[0, 2], 3.0)
        self.assertTrue(math.isnan(elevation[1, 1]))

    def test_read_csv_names_the_bad_line(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "x.csv")
            with open(path, "w") as f:
                f.write("a,b\n1,2\n3\n")
            with self.assertRaisesRegex(ReportInputError, r"x\.csv:3: 1 fields, the header has 2"):
                run_data.read_csv(path)
            self.assertIsNone(run_data.read_csv(os.path.join(d, "absent.csv")))

    def test_final_foothold_plans_are_the_last_before_each_touchdown(self):
        footholds = {"t": np.array([1.0, 1.0, 1.05, 1.05, 1.5]),
                     "leg": np.array(["LF", "RH", "LF", "RH", "LF"], dtype=object)}
        events = {"t": np.array([1.02, 1.3, 1.6, 1.7]),
                  "leg": np.array(["LF", "RH", "LF", "RF"], dtype=object),
                  "event": np.array(["touchdown", "late_touchdown", "liftoff", "touchdown"], dtype=object)}
        self.assertEqual(list(run_plots.final_foothold_plans(footholds, events)), [0, 3])
        self.assertEqual(list(run_plots.final_foothold_plans(footholds, None)), [0, 1, 2, 3, 4])

    def test_sweep_series_one_line_per_other_value(self):
        rows = [{"labels": {"variant": f"v{i}", "a": str(a), "b": b}, "max_tilt_deg_settled": 10 * a + (b == "y")}
                for i, (a, b) in enumerate([(0.5, "x"), (0.0, "x"), (0.5, "y"), (0.0, "y")])]
        series, categories = sweep_series(rows, "a", "max_tilt_deg_settled", ["a", "b"])
        self.assertIsNone(categories)
        self.assertEqual(sorted(series), ["b=x", "b=y"])
        np.testing.assert_allclose(series["b=x"][0], [0.0, 0.5])
        np.testing.assert_allclose(series["b=y"][1], [1.0, 6.0])
        series, categories = sweep_series(rows, "b", "max_tilt_deg_settled", ["a", "b"])
        self.assertEqual(categories, ["x", "y"])
        np.testing.assert_allclose(series["a=0.5"][0], [0.0, 1.0])


class RunReport(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="report-test-")

    def tearDown(self):
        shutil.rmtree(self.dir)

    def test_sim_only_run_gets_the_sim_plots_and_lists_the_rest(self):
        run = os.path.join(self.dir, "run")
        write_run_folder(run)
        path, seconds, notes = write_run_report(run)
        self.assertEqual(path, os.path.join(run, "report.html"))
        figures = sorted(os.listdir(os.path.join(run, "report_files")))
        self.assertEqual(figures, ["base_motion.png", "base_pose.png", "contact_timeline.png", "joint_torques.png"])
        with open(path) as f:
            page = f.read()
        for figure in figures:
            self.assertIn(f'src="report_files/{figure}"', page)
        self.assertIn("Not in this run's logs", page)
        self.assertIn("kinematic limits", page)  # the hip-to-foot plot needs controller_ticks.csv
        self.assertIn('<span class="fail">FAIL</span>', page)  # max tilt check
        self.assertIn("max_tilt_deg_after_settle", page)
        self.assertEqual([n for n in os.listdir(run) if n.startswith(".report")], [])

    def test_bad_input_writes_nothing(self):
        run = os.path.join(self.dir, "run")
        write_run_folder(run)
        with open(os.path.join(run, "sim_log.csv"), "a") as f:
            f.write("1,2,3\n")
        with self.assertRaisesRegex(ReportInputError, "sim_log.csv:202"):
            write_run_report(run)
        self.assertEqual(sorted(os.listdir(run)), ["commands.yaml", "metrics.json", "sim_log.csv"])

    def test_cli_exit_codes(self):
        self.assertEqual(stride_report.main([os.path.join(self.dir, "absent")]), stride_report.BAD_INPUT)
        empty = os.path.join(self.dir, "empty")
        os.makedirs(empty)
        self.assertEqual(stride_report.main([empty]), stride_report.BAD_INPUT)
        self.assertEqual(os.listdir(empty), [])
        run = os.path.join(self.dir, "run")
        write_run_folder(run)
        self.assertEqual(stride_report.main([run]), 0)
        self.assertTrue(os.path.exists(os.path.join(run, "report.html")))


    @unittest.skipUnless(shutil.which("ffmpeg"), "ffmpeg is not installed")
    def test_both_videos_are_converted_and_embedded(self):
        folder = os.path.join(self.dir, "videos")
        write_run_folder(folder)
        for name in ("video.mp4", "video_overlay.mp4"):  # MPEG-4 part 2, as the sim writes
            subprocess.run(["ffmpeg", "-nostdin", "-loglevel", "error", "-f", "lavfi", "-i",
                            "testsrc=size=64x48:rate=5:duration=1", "-c:v", "mpeg4", os.path.join(folder, name)],
                           check=True)
        path, _, notes = write_run_report(folder)
        page = open(path).read()
        self.assertEqual(page.count("<video "), 2, page)
        for stem in ("video", "video_overlay"):
            sources = [f"report_files/{stem}{suffix}" for suffix in (".mp4", ".webm")]
            embedded = [s for s in sources if f'src="{s}"' in page]
            self.assertEqual(len(embedded), 1, f"{stem}: {notes}")
            self.assertTrue(os.path.getsize(os.path.join(folder, embedded[0])) > 0)
            self.assertIn(f'href="{stem}.mp4"', page)
        self.assertLess(page.index('src="report_files/video.'), page.index('src="report_files/video_overlay.'))

    def test_without_videos_the_page_has_no_video_section(self):
        folder = os.path.join(self.dir, "novideo")
        write_run_folder(folder)
        path, _, _ = write_run_report(folder)
        self.assertNotIn("<video", open(path).read())


class SweepReport(unittest.TestCase):
    def test_sweep_table_links_runs_and_plots_each_scored_metric(self):
        with tempfile.TemporaryDirectory() as d:
            rows = []
            for i, (lam, w) in enumerate([(0.0, "1"), (0.5, "1"), (0.0, "10"), (0.5, "10")]):
                run_dir = f"sweep_scenario/v0{i}"
                write_run_folder(os.path.join(d, run_dir))
                rows.append({"labels": {"variant": f"v0{i}", "pitch_scale": str(lam), "weight": w}, "passed": i != 3,
                             "simulated_s": 1.0, "real_time_factor": 2.0, "velocity_rms_mps": 0.01 * i,
                             "yaw_rate_rms_radps": 0.02, "max_stance_slip_m": 0.001, "max_tilt_deg_settled": 3.0 + lam,
                             "min_base_height_m": 0.5, "failure": "" if i != 3 else "max_tilt", "run_dir": run_dir})
            with open(os.path.join(d, "summary.json"), "w") as f:
                json.dump({"title": "stride sweep test", "runs": 4, "passed": 3, "rows": rows}, f)
            with open(os.path.join(d, "sweep.yaml"), "w") as f:
                f.write("scenario: x\n")
            shutil.rmtree(os.path.join(d, "sweep_scenario/v02"))  # a run that left no folder: linked as it is
            shutil.rmtree(os.path.join(d, "sweep_scenario/v03"))
            path, _, problems = write_summary_report(d, with_runs=True)
            self.assertEqual(problems, [])
            with open(path) as f:
                page = f.read()
            for i in range(2):
                self.assertIn(f'href="sweep_scenario/v0{i}/report.html"', page)
                self.assertTrue(os.path.exists(os.path.join(d, f"sweep_scenario/v0{i}/report.html")))
            for i in range(2, 4):
                self.assertIn(f'href="sweep_scenario/v0{i}"', page)
            plots = sorted(os.listdir(os.path.join(d, "report_files")))
            self.assertEqual(plots, sorted(f"sweep_{m}.png" for m in SCORED))
            self.assertIn("3 of 4 runs passed", page)

    def test_folder_without_summary_is_bad_input(self):
        with tempfile.TemporaryDirectory() as d:
            with self.assertRaisesRegex(ReportInputError, "no summary.json"):
                write_summary_report(d)


if __name__ == "__main__":
    unittest.main()
