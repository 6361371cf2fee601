#!/usr/bin/env bash
# The test command (also what CI runs): install packages, build, run every
# test with CTest on 2 cores, then fuzz the deployment loader and the MCAP reader briefly.
# Benchmarks are built but not run (see README).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
(cd build && ctest -j2 --output-on-failure --timeout 600)
# A short fuzzing run of the deployment loader and the MCAP reader (libFuzzer, ASan+UBSan; own
# build directory): 15 s here, scripts/fuzz.sh 60 for the bounded run.
bash scripts/fuzz.sh 15
