#!/usr/bin/env bash
# browser_test.sh BIN_DIR SOURCE_DIR OUT_DIR PYTHON: the report in a real browser.
# A short real run (tests/report/report_walk.yaml, with video and map) is reported by
# `stride run --report`, filmed again with the controller's markers (`stride video`, its
# first 2 s) and reported again; headless Chromium must load every image and both videos
# with no console message (check_page.py), and must catch a broken copy of the page. A sweep
# report (a fixture summary over the same run) is checked the same way. Screenshots:
# OUT_DIR/run_report.png, OUT_DIR/sweep_report.png. Exit 77 (skip) without chromium.
set -euo pipefail
bin=$1 src=$2 out=$3 python=$4
check="$python $src/tests/report/check_page.py"
if ! command -v chromium >/dev/null && ! command -v chromium-browser >/dev/null; then
  echo "SKIP: chromium is not installed (tools/setup.sh installs it)"
  exit 77
fi
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$out" && mkdir -p "$out"

# bad input: a clear error, exit 2, nothing written
set +e
"$bin/stride" report "$out/absent" 2>"$out/err.txt"; code=$?
set -e
[ $code -eq 2 ] || fail "stride report on a missing folder exited $code, not 2"
grep -q "no such folder" "$out/err.txt" || fail "no 'no such folder' message: $(cat "$out/err.txt")"
mkdir "$out/not_a_run"
set +e
"$bin/stride" report "$out/not_a_run" 2>"$out/err.txt"; code=$?
set -e
[ $code -eq 2 ] || fail "stride report on a folder without sim_log.csv exited $code, not 2"
grep -q "no sim_log.csv" "$out/err.txt" || fail "no 'no sim_log.csv' message: $(cat "$out/err.txt")"
[ -z "$(ls -A "$out/not_a_run")" ] || fail "stride report wrote into a folder that is not a run: $(ls -A "$out/not_a_run")"

# the run and its report
(cd "$src" && "$bin/stride" run tests/report/report_walk.yaml --video --report --results "$out/results" \
     --run browser) > "$out/run.txt" || fail "stride run --report failed: $(tail -5 "$out/run.txt")"
run="$out/results/report_walk/browser"
[ -f "$run/report.html" ] || fail "no $run/report.html"
grep -q "^report: " "$out/run.txt" || fail "stride run --report printed no report line"
# the overlay video beside the run's own: the report embeds both
"$bin/stride" video "$run" --to 2 > "$out/video.txt" 2>&1 || fail "stride video failed: $(tail -5 "$out/video.txt")"
[ -f "$run/video_overlay.mp4" ] || fail "no $run/video_overlay.mp4"
"$bin/stride" report "$run" > "$out/report.txt" || fail "stride report failed: $(tail -5 "$out/report.txt")"
grep -q 'src="report_files/video_overlay\.' "$run/report.html" || fail "the report does not embed video_overlay.mp4"
# every figure the run logs the data for: 9 plots + 4 map layers; video.mp4 and video_overlay.mp4
$check "$run/report.html" "$out/run_report.png" --expect-images 13 --expect-videos 2

# the checker must fail on a page with a missing image
cp -r "$run" "$out/broken"
rm "$out/broken/report_files/hip_foot.png"
if $check "$out/broken/report.html" "$out/broken.png" --no-screenshot > "$out/broken.txt"; then
  fail "check_page.py passed a page with a missing image"
fi
grep -q "did not load: report_files/hip_foot.png" "$out/broken.txt" || fail "unexpected: $(cat "$out/broken.txt")"

# a sweep report over the run
"$python" "$src/tests/report/make_sweep_fixture.py" "$out/sweep" "$run"
# (the script itself: `stride report` would first rewrite the run's report, tested above)
"$python" "$src/tools/report/stride_report.py" "$out/sweep" > "$out/sweep.txt" || fail "the sweep report failed"
grep -q 'href="../results/report_walk/browser/report.html"' "$out/sweep/report.html" ||
  fail "the sweep report does not link the run's report"
# one figure per scored metric (5)
$check "$out/sweep/report.html" "$out/sweep_report.png" --expect-images 5
echo "ok: screenshots $out/run_report.png $out/sweep_report.png"
