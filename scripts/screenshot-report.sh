#!/usr/bin/env bash
# Screenshot a verification report in headless Chromium, to look at it as a reader would.
#
#   scripts/screenshot-report.sh [REPORT_DIR|index.html] [PNG] [WIDTHxHEIGHT]
#
# Defaults: /tmp/lj-report/index.html, /tmp/lj-report-shot.png, 1400x3000. Make a report to
# look at in seconds (no solve) with
#   .venv/bin/python -m verify.cli verify --suite paper --use-reference --out /tmp/lj-report
# Chromium: apt-get install -y --no-install-recommends chromium. As root it needs
# --no-sandbox. A tall HEIGHT (e.g. 40000) takes the whole page in one image.
set -euo pipefail

page="${1:-/tmp/lj-report}"
[[ -d "$page" ]] && page="$page/index.html"
png="${2:-/tmp/lj-report-shot.png}"
size="${3:-1400x3000}"
[[ -f "$page" ]] || { echo "screenshot-report: no such page: $page" >&2; exit 2; }
browser="$(command -v chromium || command -v chromium-browser || command -v google-chrome || true)"
[[ -n "$browser" ]] || { echo "screenshot-report: no chromium (apt-get install chromium)" >&2; exit 2; }

profile="$(mktemp -d)"
trap 'rm -rf "$profile"' EXIT
"$browser" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync \
  --hide-scrollbars --user-data-dir="$profile" --window-size="${size/x/,}" \
  --screenshot="$png" "file://$(realpath "$page")" 2>/dev/null
[[ -s "$png" ]] || { echo "screenshot-report: no screenshot written" >&2; exit 1; }
echo "$png"
