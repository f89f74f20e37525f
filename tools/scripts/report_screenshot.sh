#!/usr/bin/env bash
# tools/scripts/report_screenshot.sh: a picture of a `qloss report` page as a browser shows it, taken
# by headless Chromium (Debian's chromium: apt-get install chromium, or tools/install_deps.sh's
# `qloss_install_deps browser`), WebGL on the SwiftShader software renderer.
#   tools/scripts/report_screenshot.sh PAGE.html OUT.png [WIDTH [HEIGHT]]
# WIDTH x HEIGHT is the window, in CSS pixels (default 1200 x 2200: the header, the settings, the
# curves, the table and the first viewers). docs/report.png, which the README shows, is
#   tools/scripts/report_screenshot.sh runs/demo/report.html docs/report.png
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 PAGE.html OUT.png [WIDTH [HEIGHT]]" >&2; exit 2; }
page=$(realpath "$1")
out=$(realpath -m "$2")
width=${3:-1200}
height=${4:-2200}
chromium=${QLOSS_CHROMIUM:-$(command -v chromium || command -v chromium-browser || true)}
[ -n "$chromium" ] || { echo "$0: chromium not found (apt-get install chromium)" >&2; exit 1; }
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
# --no-sandbox: Chromium's sandbox refuses to run as root. The page draws when it loads; the
# virtual time budget lets it finish before the picture is taken.
"$chromium" --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader --disable-dev-shm-usage --no-first-run \
  --user-data-dir="$profile" --hide-scrollbars --window-size="$width,$height" --virtual-time-budget=30000 \
  --screenshot="$out" "file://$page" 2>/dev/null
[ -s "$out" ] || { echo "$0: chromium wrote no picture" >&2; exit 1; }
echo "$out"
