#!/usr/bin/env bash
# A campaign's report.html renders in a browser: headless Chromium loads it
# (no network: the figures are embedded) and every figure it has decodes
# (the page's script writes data-figures and data-figures-loaded on <body>).
# Exits 77 (skipped) if chromium is not installed.
#   report_render_test.sh SBW SOURCE_DIR
set -euo pipefail
sbw=${1:?usage: report_render_test.sh SBW SOURCE_DIR}
src=${2:?}
browser=$(command -v chromium || command -v chromium-browser || true)
[[ -n $browser ]] || { echo "SKIP: no chromium"; exit 77; }
work=$(mktemp -d /tmp/sbw_report_test.XXXXXX)
trap 'rm -rf "$work"' EXIT

cat > "$work/campaign.yaml" << YAML
name: render-test
base: $src/deployment/paper.yaml
set: {duration: 8.0, components.plant.params.substeps: 5}
variants: {ftc: {}, no_ftc: {components.controller.params.fault_compensation: false}}
axes:
  eta: {path: faults.paper.params.eta, values: [0.3, 0.8]}
  u_k: {path: faults.paper.params.u_k, values: [0, 30]}
report: {x: eta, y: u_k}
YAML
"$sbw" campaign "$work/campaign.yaml" --out "$work/out" --jobs 2 --quiet
for f in runs.csv summary.md; do test -s "$work/out/$f" || { echo "FAIL: no $f"; exit 1; }; done

timeout 120 "$browser" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync --user-data-dir="$work/profile" \
  --virtual-time-budget=5000 --dump-dom "file://$work/out/report.html" > "$work/dom.html" 2> "$work/chromium.log" || {
  echo "FAIL: chromium exited $?"; tail -20 "$work/chromium.log"; exit 1; }
body=$(grep -o '<body[^>]*>' "$work/dom.html" | head -1)
figures=$(sed -n 's/.*data-figures="\([0-9]*\)".*/\1/p' <<< "$body")
loaded=$(sed -n 's/.*data-figures-loaded="\([0-9]*\)".*/\1/p' <<< "$body")
if [[ -z $figures || -z $loaded ]]; then
  echo "FAIL: the page's script did not run: $body"
  exit 1
fi
if ((figures < 3 || loaded != figures)); then
  echo "FAIL: $loaded of $figures figures decoded (expected at least 3, all)"
  exit 1
fi
grep -q 'render-test' "$work/dom.html" || { echo "FAIL: the campaign's name is not on the page"; exit 1; }
echo "PASS: report.html renders, $loaded of $figures figures decoded"
