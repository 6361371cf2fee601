#!/usr/bin/env bash
# One command on a fresh machine: install the Debian packages, build, and run
# the paper scenario (deployment/paper.yaml) in one process.
# Results: runs/paper/{recording.csv,summary.json,deployment.resolved.yaml}.
# Usage: scripts/quickstart.sh [DEPLOYMENT] [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
deployment=${1:-deployment/paper.yaml}
out=${2:-runs/$(basename "$deployment" .yaml)}
bash scripts/setup.sh
bash scripts/build.sh
./build/sbw run "$deployment" --out "$out"
echo
echo "sbw is $PWD/build/sbw. To call it as 'sbw' (README.md's examples) in this shell:"
echo "  export PATH=\"$PWD/build:\$PATH\""
