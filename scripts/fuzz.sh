#!/usr/bin/env bash
# Fuzzes the deployment loader and the MCAP reader with libFuzzer (clang,
# -fsanitize=fuzzer,address,undefined), SECONDS each (default 60). The
# loader starts from the shipped deployments; the reader from short
# recordings of the paper run (zstd, lz4, uncompressed) when build/sbw
# exists, else from the MCAP magic alone. Exit 0: no finding. A finding
# leaves its input in build-fuzz/findings/ and exits non-zero.
# Usage: scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
# clang and its sanitizer/fuzzer runtime: only this script needs them.
if [ "$(dpkg-query -W -f='${Status}\n' clang libclang-rt-14-dev 2>/dev/null | grep -c 'install ok installed')" != 2 ]; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO apt-get update -qq && $SUDO apt-get install -y -qq --no-install-recommends clang libclang-rt-14-dev
fi
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DSBW_SANITIZE=address,undefined -DSBW_FUZZ=ON -DSBW_BUILD_TESTS=OFF -DSBW_BUILD_BENCHMARKS=OFF > /dev/null
cmake --build build-fuzz -j2 --target fuzz_deployment fuzz_mcap_reader
mkdir -p build-fuzz/corpus build-fuzz/corpus_mcap build-fuzz/findings
cp deployment/*.yaml build-fuzz/corpus/
printf '\x89MCAP0\r\n' > build-fuzz/corpus_mcap/magic.mcap
if [ -x build/sbw ]; then
  seeds=$(mktemp -d)
  for c in zstd lz4 none; do
    build/sbw run deployment/paper.yaml --out "$seeds/$c" --duration 0.005 --quiet \
      --set components.recorder.params.format=mcap --set components.recorder.params.compression=$c > /dev/null
    cp "$seeds/$c/recording.mcap" "build-fuzz/corpus_mcap/paper_$c.mcap"
  done
  rm -rf "$seeds"
fi
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export ASAN_OPTIONS=detect_leaks=1
fuzz() {  # TARGET CORPUS
  ./build-fuzz/"$1" build-fuzz/"$2" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
    -max_len=65536 -artifact_prefix=build-fuzz/findings/ -print_final_stats=1
}
fuzz fuzz_deployment corpus
fuzz fuzz_mcap_reader corpus_mcap
echo "fuzz: $seconds s each of the deployment loader and the MCAP reader without a finding"
