#!/usr/bin/env bash
# Opens kinsym's report.html in headless Chromium and fails on any console message or uncaught
# exception, on a reference to an external resource (the report must be self-contained), or when
# the rendered page holds fewer inline SVG figures than report.md lists.
#
# Usage: scripts/check_report_html.sh [DIR]   (DIR defaults to kinsym-paper, the report's default)
# Write the report first: cargo run --release -p kinsym --bin kinsym -- paper
# Needs Debian's chromium; installs it with apt-get when missing (root, or set CHROMIUM=path).
set -euo pipefail

dir=${1:-kinsym-paper}
html="$dir/report.html"
md="$dir/report.md"
if [[ ! -f "$html" || ! -f "$md" ]]; then
    echo "check_report_html: no $html or $md; run: cargo run --release -p kinsym --bin kinsym -- paper --out $dir" >&2
    exit 1
fi
chromium=${CHROMIUM:-chromium}
if ! command -v "$chromium" >/dev/null; then
    echo "check_report_html: installing Debian's chromium" >&2
    apt-get install -y chromium >/dev/null
fi

dom=$(mktemp)
log=$(mktemp)
trap 'rm -f "$dom" "$log"' EXIT
timeout 120 "$chromium" --headless --no-sandbox --disable-gpu --enable-logging=stderr --v=0 \
    --dump-dom "file://$(realpath "$html")" >"$dom" 2>"$log"

status=0
if grep -E ':CONSOLE|Uncaught' "$log"; then
    echo "check_report_html: FAIL: the page wrote to the console (above)" >&2
    status=1
fi
external=$(grep -Eo '(src|href)="[^"#][^"]*"' "$html" | grep -v '"data:' || true)
if [[ -n "$external" ]]; then
    echo "$external"
    echo "check_report_html: FAIL: external resources (above); the report must be self-contained" >&2
    status=1
fi
figures=$(grep -c '^!\[' "$md" || true)
svgs=$( (grep -o '<svg' "$dom" || true) | wc -l)
if ((svgs < figures)); then
    echo "check_report_html: FAIL: report.md lists $figures figures, the rendered page holds $svgs <svg>" >&2
    status=1
fi
sections=$(grep -c '<h2' "$dom" || true)
if ((sections == 0)); then
    echo "check_report_html: FAIL: the rendered page has no sections (<h2>)" >&2
    status=1
fi
if ((status == 0)); then
    echo "check_report_html: OK: $html loads in headless Chromium without console messages; $sections sections, $svgs inline SVG figures ($figures in report.md), no external resources"
fi
exit $status
