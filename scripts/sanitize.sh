#!/usr/bin/env bash
# Builds everything with sanitizers in a build directory of its own and runs
# tests there; any sanitizer report fails the run.
#
#   scripts/sanitize.sh            AddressSanitizer + UndefinedBehaviorSanitizer (gcc,
#                                  build-asan/): the unit, system and campaign tests
#   scripts/sanitize.sh --dds      ... and the DDS tests (Distributed.*, Security.*, Live.*,
#                                  Interop.*), with ASan's new-delete-type-mismatch check off:
#                                  Fast DDS 2.9 itself frees the statistics endpoints it
#                                  allocates with a mismatched delete (StatisticsReaderImpl/
#                                  StatisticsWriterImpl -> ~RTPSReader/~RTPSWriter, on every
#                                  participant teardown; not our code, see DDS_NOTES.md)
#   scripts/sanitize.sh --thread   ThreadSanitizer (gcc, build-tsan/): the unit tests and the
#                                  recording tests (Mcap.*, Live.*, Replay.*: the writer and
#                                  compressor threads, the live view's server thread)
#   scripts/sanitize.sh --thread --dds
#                                  ... and the DDS transport tests (Distributed.*, Security.*:
#                                  the receive threads that run the step loop, dds/loop_fiber.h)
#
# Under TSan, Fast DDS and Cyclone DDS come from Debian, not built with
# -fsanitize=thread: TSan sees their locks only through the pthread
# interceptors and none of their inter-process synchronisation, so it reports
# what it cannot judge inside them. scripts/tsan.supp suppresses reports
# inside their frames only, each with its reason; a race whose racing access
# is in our code still fails the run (a process with a report exits 66 and
# its test fails).
set -euo pipefail
cd "$(dirname "$0")/.."
thread=false
dds=false
for arg in "$@"; do
  case "$arg" in
    --thread) thread=true ;;
    --dds) dds=true ;;
    *) echo "sanitize.sh: unknown option '$arg' (--thread, --dds)" >&2; exit 2 ;;
  esac
done
if $thread; then
  cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSBW_SANITIZE=thread \
    -DSBW_BUILD_BENCHMARKS=OFF > /dev/null
  cmake --build build-tsan -j2
  export TSAN_OPTIONS="halt_on_error=0 second_deadlock_stack=1 suppressions=$PWD/scripts/tsan.supp"
  cd build-tsan
  # -j1 for the multi-process tests: under TSan each process is 5-15x slower,
  # two 7-process launches at once would meet their own timeouts.
  ./tests/unit_tests --gtest_brief=1
  ./tests/dds_unit_tests --gtest_brief=1
  tests='^(Mcap|Live|Replay)\.'
  $dds && tests='^(Distributed|Security|Mcap|Live|Replay)\.'
  ctest -j1 --output-on-failure --timeout 900 -R "$tests"
  echo "sanitize --thread$($dds && echo ' --dds'): no report outside scripts/tsan.supp"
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
if $dds; then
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
