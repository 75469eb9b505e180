#!/usr/bin/env python3
"""check_page.py PAGE.html SCREENSHOT.png [--expect-images N] [--expect-video | --expect-videos N] [--no-screenshot]

Opens a stride report in headless Chromium and fails (exit 1, naming each problem) when
an <img> or <video> did not load, the page's media check (tools/report/html_page.py)
did not finish, a script error happened, or the browser logged any console message (a
report page logs none); then saves a full-width screenshot. Exit 77 (ctest's skip) with
a message when chromium is not installed.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys

SKIP = 77
FLAGS = ["--headless", "--disable-gpu", "--no-sandbox", "--hide-scrollbars", "--mute-audio",
         "--autoplay-policy=no-user-gesture-required"]


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def problems_in(dom, console_lines, expect_images, expect_videos):
    """The DOM chromium dumped and its console log lines -> list of problems (empty: the page is good)."""
    problems = []
    body = re.search(r"<body([^>]*)>", dom)
    attributes = body.group(1) if body else ""
    if 'data-report-check="done"' not in attributes:
        problems.append("the page's media check did not finish (data-report-check not 'done')")
    errors = re.search(r'data-script-errors="(\d+)"', attributes)
    if errors and int(errors.group(1)) > 0:
        problems.append(f"{errors.group(1)} script error(s) on the page")
    images = re.findall(r"<img\b[^>]*>", dom)
    videos = re.findall(r"<video\b[^>]*>", dom)
    for tag in images + videos:
        if 'data-loaded="1"' not in tag:
            src = re.search(r'src="([^"]*)"', tag)
            problems.append(f"did not load: {src.group(1) if src else tag[:80]}")
    if expect_images is not None and len(images) < expect_images:
        problems.append(f"{len(images)} images on the page, expected at least {expect_images}")
    if expect_videos and len(videos) < expect_videos:
        problems.append(f"{len(videos)} <video> on the page, expected at least {expect_videos}")
    problems += [f"console: {line.strip()}" for line in console_lines]
    return problems


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("page")
    parser.add_argument("screenshot")
    parser.add_argument("--expect-images", type=int)
    parser.add_argument("--expect-video", action="store_const", const=1, dest="expect_videos",
                        help="the same as --expect-videos 1")
    parser.add_argument("--expect-videos", type=int, dest="expect_videos")
    parser.add_argument("--no-screenshot", action="store_true", help="only check (one browser start less)")
    args = parser.parse_args(argv)
    chromium = find_chromium()
    if chromium is None:
        print("SKIP: chromium is not installed (tools/setup.sh installs it): the page was not opened in a browser")
        return SKIP
    if not os.path.exists(args.page):
        print(f"FAIL: {args.page} does not exist")
        return 1
    url = "file://" + os.path.abspath(args.page)
    dump = subprocess.run([chromium, *FLAGS, "--enable-logging=stderr", "--v=0", "--virtual-time-budget=15000",
                           "--dump-dom", url], capture_output=True, text=True, timeout=120)
    console = [line for line in dump.stderr.splitlines() if ":CONSOLE" in line]
    problems = problems_in(dump.stdout, console, args.expect_images, args.expect_videos)
    if dump.returncode != 0:
        problems.append(f"chromium --dump-dom exited with {dump.returncode}")
    if args.no_screenshot:
        for p in problems:
            print(f"FAIL: {p}")
        return 1 if problems else 0
    shot = subprocess.run([chromium, *FLAGS, "--virtual-time-budget=15000", "--window-size=1300,6000",
                           f"--screenshot={os.path.abspath(args.screenshot)}", url],
                          capture_output=True, text=True, timeout=120)
    if shot.returncode != 0 or not os.path.exists(args.screenshot) or os.path.getsize(args.screenshot) == 0:
        problems.append(f"no screenshot written (chromium exited with {shot.returncode})")
    for p in problems:
        print(f"FAIL: {p}")
    if problems:
        return 1
    n_images = len(re.findall(r"<img\b", dump.stdout))
    print(f"ok: {n_images} images and {len(re.findall(r'<video', dump.stdout))} videos loaded, no console messages; "
          f"screenshot {args.screenshot}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
