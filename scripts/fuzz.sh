#!/usr/bin/env bash
# Fuzzes the deployment loader with libFuzzer (clang, -fsanitize=fuzzer,
# address,undefined) for SECONDS (default 60), starting from the shipped
# deployments. Exit 0: no finding. A finding leaves its input in
# build-fuzz/findings/ and exits non-zero.
# Usage: scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
# clang and its sanitizer/fuzzer runtime: only this script needs them.
if [ "$(dpkg-query -W -f='${Status}\n' clang libclang-rt-14-dev 2>/dev/null | grep -c 'install ok installed')" != 2 ]; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO apt-get update -qq && $SUDO apt-get install -y -qq --no-install-recommends clang libclang-rt-14-dev
fi
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DSBW_SANITIZE=address,undefined -DSBW_FUZZ=ON -DSBW_BUILD_TESTS=OFF -DSBW_BUILD_BENCHMARKS=OFF > /dev/null
cmake --build build-fuzz -j2 --target fuzz_deployment
mkdir -p build-fuzz/corpus build-fuzz/findings
cp deployment/*.yaml build-fuzz/corpus/
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export ASAN_OPTIONS=detect_leaks=1
./build-fuzz/fuzz_deployment build-fuzz/corpus -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
  -max_len=65536 -artifact_prefix=build-fuzz/findings/ -print_final_stats=1
echo "fuzz: $seconds s without a finding"
