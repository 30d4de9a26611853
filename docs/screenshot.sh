#!/usr/bin/env bash
# Renders the report and its key figure in headless Chromium (Debian's `chromium` package) and
# keeps the PNGs under docs/ for the README. Usage: bash docs/screenshot.sh
set -euo pipefail
cd "$(dirname "$0")/.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo run --release --quiet -- report --out "$work/report.html"
cargo run --release --quiet -- plot bode --fmin 0.5 --fmax 20 --out "$work/bode.svg"
shot() { # URL WIDTHxHEIGHT OUT
  chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --user-data-dir="$work/profile" --hide-scrollbars --window-size="$2" \
    --screenshot="$3" "$1" >/dev/null 2>&1
}
shot "file://$work/bode.svg" 900,760 docs/figure3-bode.png
shot "file://$work/report.html" 1100,1800 docs/report.png
echo "wrote docs/figure3-bode.png docs/report.png"
