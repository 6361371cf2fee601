#!/usr/bin/env bash
# Installs every Debian package the project builds, tests or plots with.
# Idempotent: packages already present are left alone. Needs root (or sudo).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools  # DDS transport + IDL code generation
  libeigen3-dev                                            # fixed-size linear algebra in the control law
  libyaml-cpp-dev                                          # deployment files (with line numbers for errors)
  libcli11-dev                                             # the `sbw` command line
  libspdlog-dev libfmt-dev                                 # logging and formatting
  nlohmann-json3-dev                                       # summary.json
  libgtest-dev libgmock-dev googletest                     # unit and system tests
  libbenchmark-dev                                         # benchmarks
  python3 python3-matplotlib python3-numpy python3-yaml   # plots (the observer gain from deployment.resolved.yaml)
  iproute2 procps                                          # multi-host (namespace) tests, process checks
  time                                                     # /usr/bin/time: memory of the hostile-input test
  libsqlite3-dev sqlite3                                   # the campaign run store (campaign.sqlite)
  slurm-wlm munge                                          # campaign shards as Slurm job arrays (and their test)
  chromium                                                 # headless render check of campaign report.html
  openssl                                                  # sbw security init: CA, identities, signed documents
  libzstd-dev liblz4-dev zlib1g-dev                        # MCAP recordings: chunk compression, CRC-32
  libwebsocketpp-dev libasio-dev                           # --live: the Foxglove WebSocket server
  cyclonedds-dev cyclonedds-tools                          # the interop test: a Cyclone DDS reader of a launch
  libboost-context-dev                                     # the step loop as a fiber its receive thread resumes (dds/loop_fiber.h)
  rt-tests                                                 # cyclictest: the machine's wake-up latency in bench_distributed.py
  linux-perf                                               # perf sched traces: what held the CPUs at a miss (bench_miss_causes.py)
  stress-ng                                                # scripts/test.sh --stress: busy loops beside the suite
  git                                                      # the tour test: the source tree is left clean
  clang-format clang-tidy                                  # scripts/lint.sh: the format check and the static checks
)

# Node.js runs the MCAP test's readers (npm @mcap/core, @foxglove/omgidl-*),
# which the project did not write. A machine that already has node and npm
# (e.g. from NodeSource) keeps them: Debian's npm would conflict with those.
install_node_modules() {
  if ! command -v node > /dev/null || ! command -v npm > /dev/null; then
    echo "setup: installing nodejs npm"
    ${SUDO} apt-get install -y -qq --no-install-recommends nodejs npm ||
      echo "setup: warning: nodejs/npm not installed; the MCAP test will fail"
  fi
  local dir
  dir="$(dirname "$0")/../tests/mcap"
  if [[ ! -d "$dir/node_modules" || "$dir/package-lock.json" -nt "$dir/node_modules" ]]; then
    echo "setup: npm ci in tests/mcap"
    # Not fatal: only the MCAP test needs them, and it says so if they are missing.
    (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error && touch node_modules) ||
      echo "setup: warning: npm ci failed in tests/mcap (no npm registry?); the MCAP test will fail"
  fi
}

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
if ((${#missing[@]} == 0)); then
  echo "setup: all ${#packages[@]} packages already installed"
else
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
install_node_modules
echo "setup: done"
