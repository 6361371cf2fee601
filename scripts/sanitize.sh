#!/usr/bin/env bash
# Builds everything with AddressSanitizer + UndefinedBehaviorSanitizer (gcc)
# into build-asan/ and runs the unit, system and campaign tests there; any
# sanitizer report fails the run. Only one check is turned off, and only for
# the DDS tests if they are run (`--dds`): Fast DDS 2.9 itself frees the
# statistics endpoints it allocates with a mismatched delete
# (new-delete-type-mismatch, StatisticsReaderImpl/StatisticsWriterImpl ->
# ~RTPSReader/~RTPSWriter, measured on every participant teardown; not our
# code, see ../shared/design/DDS_NOTES.md).
#
# --thread: ThreadSanitizer instead (gcc, build-tsan/), over the DDS
# transport tests (Distributed.*, Security.*), the unit tests, and the
# recording tests (Mcap.*, Live.*, Replay.*: the writer and compressor
# threads, the live view's server thread). Fast DDS is not built with
# TSan, so reports inside it are suppressed by scripts/tsan.supp - only
# those, each with the reason; a race whose racing access is in our code
# still fails the run (a process with a report exits 66 and its test fails).
# Usage: scripts/sanitize.sh [--dds | --thread]
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = "--thread" ]; then
  cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSBW_SANITIZE=thread \
    -DSBW_BUILD_BENCHMARKS=OFF > /dev/null
  cmake --build build-tsan -j2
  export TSAN_OPTIONS="halt_on_error=0 second_deadlock_stack=1 suppressions=$PWD/scripts/tsan.supp"
  cd build-tsan
  # -j1 for the multi-process tests: under TSan each process is 5-15x slower,
  # two 7-process launches at once would meet their own timeouts.
  ./tests/unit_tests --gtest_brief=1
  ctest -j1 --output-on-failure --timeout 900 -R '^(Distributed|Security|Mcap|Live|Replay)\.'
  echo "sanitize --thread: no report outside scripts/tsan.supp"
  exit 0
fi
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSBW_SANITIZE=address,undefined \
  -DSBW_BUILD_BENCHMARKS=OFF > /dev/null
cmake --build build-asan -j2
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1
# Timing, memory-bound and external-tool tests do not belong under a sanitizer
# (it is 2-5x slower and reserves terabytes of address space); Interop and
# Live launch over DDS, so they come with --dds.
exclude='^(Realtime|MultiHost|Campaign\.Slurm|Campaign\.Report|Reproduction|Files|Input|Distributed|Security\.|Interop|Live)'
if [ "${1:-}" = "--dds" ]; then
  # The DDS tests too, with ASan's new-delete-type-mismatch check off (it
  # cannot be suppressed by frame; the one report it gives is Fast DDS's).
  export ASAN_OPTIONS="$ASAN_OPTIONS:new_delete_type_mismatch=0"
  # The stall tests time a SIGSTOP against the input timeout: under a
  # sanitizer (and next to each other) the resumed process is too slow.
  exclude='^(Realtime|MultiHost|Campaign\.Slurm|Campaign\.Report|Reproduction|Files|Input|Distributed\.AStall)'
fi
cd build-asan
ctest -j2 --output-on-failure -E "$exclude"
echo "sanitize: no report"
