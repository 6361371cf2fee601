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
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
