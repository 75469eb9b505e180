"""The report of one run: RUN_DIR/report.html with its figures in RUN_DIR/report_files/.

write_run_report(run_dir) draws every figure of run_plots.ALL_PLOTS the run has data for
into a staging folder, then swaps it in and writes report.html atomically: a failure
leaves the previous report (or none), never a half-written one.
"""
import os
import shutil
import subprocess
import tempfile
import time

import html_page as hp
import run_plots
from run_data import RunData

FILES_DIR = "report_files"
# the sim's video.mp4 and stride-video's video_overlay.mp4 are MPEG-4 part 2 (OpenCV
# 'mp4v'), which browsers do not decode: the page shows H.264 copies made with ffmpeg
# (VP8 WebM where libx264 is missing); ENCODINGS[i] = (file suffix, MIME type, codec args)
BROWSER_VIDEO_ENCODINGS = (
    (".mp4", "video/mp4", ["-c:v", "libx264", "-preset", "ultrafast", "-pix_fmt", "yuv420p",
                           "-movflags", "+faststart", "-an"]),
    (".webm", "video/webm", ["-c:v", "libvpx", "-deadline", "realtime", "-cpu-used", "16", "-b:v", "800k", "-an"]),
)
# the run's videos: (RunData attribute, caption)
VIDEOS = (
    ("video", "as simulated"),
    ("overlay_video",
     "filmed again by <code>stride video</code> with what the controller thought: planned footholds (magenta), "
     "support polygon (cyan), estimated contact (green) or none (red); the legend is in the frames"),
)

SUMMARY_KEYS = ("tick_median_us", "tick_max_us", "deadline_overruns", "wbc_solves", "wbc_failed",
                "planner_cycles", "planner_sqp_failures", "planner_cycle_median_ms", "planner_cycle_max_ms",
                "touchdowns_early", "touchdowns_late", "touchdowns_missed", "footholds_moved_to_safe",
                "footholds_unsafe", "torque_clamps", "safety_trips", "safety_reason", "depth_frames_fused",
                "log_records_dropped")


def _metrics_section(run):
    m = run.metrics
    if m is None:
        return "<h2>Pass criteria</h2><p class=\"fail\">No metrics.json: the run was not scored.</p>\n"
    out = [f"<h2>Pass criteria: {hp.verdict(m.get('passed', False))}</h2>"]
    facts = [("scenario", hp.esc(m.get("scenario", "?"))), ("blind", hp.number(m.get("blind", False))),
             ("simulated", f"{hp.number(m.get('simulated_s'))} s"), ("wall time", f"{hp.number(m.get('wall_time_s'))} s"),
             ("real-time factor", hp.number(m.get("real_time_factor"), 3))]
    if m.get("problem"):
        facts.append(("problem", f"<span class=\"fail\">{hp.esc(m['problem'])}</span>"))
    if m.get("interrupted"):
        facts.append(("interrupted", hp.esc(m.get("interrupt_signal", "yes"))))
    out.append(hp.table(("", ""), facts))
    rows = [(hp.esc(name), hp.verdict(c.get("passed", False)), hp.number(c.get("value")), hp.number(c.get("limit")))
            for name, c in (m.get("checks") or {}).items()]
    out.append(hp.table(("criterion", "result", "value", "limit"), rows, numeric=(2, 3)))
    return "\n".join(out)


def _controller_section(run):
    s = run.controller_summary
    if not s:
        return ""
    rows = [(hp.esc(k), hp.number(s[k])) for k in SUMMARY_KEYS if k in s]
    return "<h2>Controller summary</h2>\n" + hp.table(("controller_summary.json", "value"), rows, numeric=(1,))


class BrowserVideo:
    """Converts one of the run's videos for the browser in the background (ffmpeg is its
    own process, so it runs beside the plotting); html() waits for it and returns the
    video's part of the page."""

    def __init__(self, path, caption, files_dir, notes, ffmpeg):
        self.path, self.caption, self.files_dir, self.notes, self.ffmpeg = path, caption, files_dir, notes, ffmpeg
        self.name = os.path.basename(path)
        self.encodings = list(BROWSER_VIDEO_ENCODINGS)
        self.process = self._start() if self.ffmpeg else None

    def _output(self, suffix):
        return os.path.splitext(self.name)[0] + suffix

    def _start(self):
        suffix, _, codec_args = self.encodings[0]
        return subprocess.Popen([self.ffmpeg, "-nostdin", "-y", "-loglevel", "error", "-i", self.path,
                                 *codec_args, os.path.join(self.files_dir, self._output(suffix))],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)

    def _wait(self):
        complaints = []
        while self.process is not None:
            _, stderr = self.process.communicate()
            suffix, mime, _ = self.encodings.pop(0)
            if self.process.returncode == 0:
                return f"{FILES_DIR}/{self._output(suffix)}", mime
            complaints.append(stderr.strip()[:200])
            self.process = self._start() if self.encodings else None
        self.notes.append(f"ffmpeg could not convert {self.name} for the browser: " + " / ".join(complaints))
        return self.name, "video/mp4"

    def html(self):
        if self.ffmpeg:
            source, kind = self._wait()
        else:
            source, kind = self.name, "video/mp4"
            self.notes.append(f"ffmpeg is missing: the page links {self.name} as it is (MPEG-4 part 2, which "
                              "browsers do not play); install ffmpeg (tools/setup.sh) for a playable video")
        return (f"<figure class=\"video\"><video controls muted preload=\"auto\" width=\"640\">"
                f"<source src=\"{hp.esc(source)}\" type=\"{kind}\"></video>\n"
                f"<figcaption><a href=\"{hp.esc(self.name)}\">{hp.esc(self.name)}</a> (as recorded): "
                f"{self.caption}</figcaption></figure>\n")

    def cancel(self):
        if self.process is not None and self.process.poll() is None:
            self.process.kill()
            self.process.wait()


def _start_videos(run, files_dir, notes):
    """A BrowserVideo for each video the run folder has, their conversions started."""
    ffmpeg = shutil.which("ffmpeg")
    return [BrowserVideo(getattr(run, attribute), caption, files_dir, notes, ffmpeg)
            for attribute, caption in VIDEOS if getattr(run, attribute)]


def _video_section(videos):
    if not videos:
        return ""
    return "<h2>Video</h2>\n<div class=\"videos\">\n" + "".join(v.html() for v in videos) + "</div>\n"


def _map_layers_section(run):
    if not run.map_layers:
        return ""
    images = "".join(f"<a href=\"{hp.esc(n)}\"><img class=\"layer\" src=\"{hp.esc(n)}\" alt=\"{hp.esc(n)}\" "
                     f"title=\"{hp.esc(n)}\"></a>" for n in run.map_layers)
    return f"<h2>Map layers at the end of the run</h2>\n<p>{images}</p>\n"


def _figure_html(figure):
    src = f"{FILES_DIR}/{figure.file}"
    return (f"<figure><h3>{hp.esc(figure.title)}</h3><img class=\"plot\" src=\"{hp.esc(src)}\" "
            f"alt=\"{hp.esc(figure.title)}\"><figcaption>{hp.esc(figure.caption)}</figcaption></figure>")


def write_run_report(run_dir):
    """Writes run_dir/report.html (and run_dir/report_files/); returns (path, seconds, notes)."""
    start = time.monotonic()
    run = RunData(run_dir)
    staging = tempfile.mkdtemp(prefix=".report_files-", dir=run_dir)
    notes = []
    videos = _start_videos(run, staging, notes)
    try:
        figures, missing = [], []
        for plot in run_plots.ALL_PLOTS:
            figure = plot(run, staging)
            if figure is None:
                missing.append(plot.__doc__.split("(")[0].strip().rstrip("."))
            else:
                figures.append(figure)
        video_html = _video_section(videos)
        title = f"stride run {os.path.basename(os.path.dirname(os.path.abspath(run_dir)))} / " \
                f"{os.path.basename(os.path.abspath(run_dir))}"
        body = [_metrics_section(run), video_html, "<h2>Plots</h2>", *(_figure_html(f) for f in figures)]
        if missing:
            body.append(hp.bullet_list("Not in this run's logs", missing))
        body += [_map_layers_section(run), _controller_section(run)]
        if notes:
            body.append(hp.bullet_list("Notes", notes))
        body.append(f"<p>Generated by tools/report/stride_report.py in {time.monotonic() - start:.1f} s.</p>")
        hp.publish_folder(staging, os.path.join(run_dir, FILES_DIR))
        staging = None
        path = os.path.join(run_dir, "report.html")
        hp.write_atomically(path, hp.page(title, "\n".join(body)))
        return path, time.monotonic() - start, notes
    finally:
        for video in videos:
            video.cancel()
        if staging and os.path.isdir(staging):
            shutil.rmtree(staging)
