#!/usr/bin/env bash
# Format and static checks of stride's C++ (.clang-format, .clang-tidy at the root).
#
#   tools/lint.sh --format [FILES...]   clang-format check (no FILES: the whole tree)
#   tools/lint.sh --fix-format [FILES...]  rewrite the files in place
#   tools/lint.sh --tidy [--since REF] [FILES...]
#                 clang-tidy on FILES, or on the .cc files changed since REF (default:
#                 the whole tree); needs build/release/compile_commands.json (tools/build.sh)
# Exits 1 when a check fails, 2 for bad usage.
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-}"
shift || true
sources() { git ls-files 'controller/*.cc' 'controller/*.h' 'sim/*.cc' 'sim/*.h' 'tools/*.cc' 'tools/*.h' \
  'terrain_scenes/*.cc' 'terrain_scenes/*.h' 'scenarios/*.cc' 'scenarios/*.h' 'tests/*.cc' 'tests/*.h' \
  'bench/*.cc' 'bench/*.h' | grep -v '^tests/architecture/violation_tree/'; }
case "$mode" in
  --format|--fix-format)
    files=("$@")
    if ((${#files[@]} == 0)); then mapfile -t files < <(sources); fi
    if [ "$mode" = --fix-format ]; then
      clang-format -i "${files[@]}"
      exit 0
    fi
    bad=0
    for f in "${files[@]}"; do
      if ! clang-format --dry-run -Werror "$f" > /dev/null 2>&1; then
        echo "lint: $f is not formatted (tools/lint.sh --fix-format $f)"
        bad=1
      fi
    done
    ((bad == 0)) && echo "lint: ${#files[@]} files formatted"
    exit $bad
    ;;
  --tidy)
    since=""
    if [ "${1:-}" = --since ]; then since="$2"; shift 2; fi
    files=("$@")
    if ((${#files[@]} == 0)); then
      if [ -n "$since" ]; then
        mapfile -t files < <(git diff --name-only --diff-filter=AM "$since" -- | grep -E '\.cc$' \
          | grep -v '^tests/architecture/violation_tree/' || true)
      else
        mapfile -t files < <(sources | grep -E '\.cc$')
      fi
    fi
    if ((${#files[@]} == 0)); then echo "lint: no .cc files to check"; exit 0; fi
    db=build/release/compile_commands.json
    [ -f "$db" ] || { echo "lint: $db missing: run tools/build.sh first" >&2; exit 2; }
    printf '%s\n' "${files[@]}" | xargs -P 2 -n 4 clang-tidy -p build/release --quiet 2> /dev/null \
      | tee /tmp/stride-lint-tidy.$$ | grep -E 'warning:|error:' || true
    if grep -qE 'warning:|error:' /tmp/stride-lint-tidy.$$; then rm -f /tmp/stride-lint-tidy.$$; exit 1; fi
    rm -f /tmp/stride-lint-tidy.$$
    echo "lint: clang-tidy clean on ${#files[@]} files"
    ;;
  *)
    echo "usage: tools/lint.sh --format|--fix-format [FILES...] | --tidy [--since REF] [FILES...]" >&2
    exit 2
    ;;
esac
