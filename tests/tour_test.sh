#!/usr/bin/env bash
# The README's tour, run as written: every command of its "A ten-minute
# tour" section, after the line of "The two commands" that puts sbw on the
# PATH, then every example of `sbw --help`. It runs in a copy of the source
# tree (the files git tracks, committed in a scratch repository) with the
# build under test as its build/, and fails on
#   - an exit code other than the documented one (0, or "# exit N" after the command),
#   - a Python traceback, a C++ "what():" or "terminate called" in any output,
#   - a file left in the source tree (`git status --porcelain` not empty afterwards),
#   - a RUNNING file left in an output directory.
#   tour_test.sh SBW SOURCE_DIR
set -uo pipefail
sbw=${1:?usage: tour_test.sh SBW SOURCE_DIR}
src=${2:?}
build=$(cd "$(dirname "$sbw")" && pwd)
command -v git > /dev/null || { echo "SKIP: git is not installed"; exit 77; }
readme="$src/README.md"

# The commands: the tour's ```sh blocks, in order; the PATH line from "The two commands".
section() {  # HEADING: the lines of that ## section's ```sh blocks
  awk -v h="## $1" '
    $0 == h { on = 1; next }
    on && /^## / { exit }
    on && /^```sh$/ { block = 1; next }
    on && /^```$/ { block = 0; next }
    on && block && NF && $1 !~ /^#/ { print }' "$readme"
}
path_line=$(section "The two commands" | grep '^export PATH=')
mapfile -t tour < <(section "A ten-minute tour")
[[ -n $path_line ]] || { echo "FAIL: README.md's 'The two commands' has no export PATH line"; exit 1; }
((${#tour[@]} >= 8)) || { echo "FAIL: only ${#tour[@]} commands found in README.md's tour"; exit 1; }

work=$(mktemp -d /tmp/sbw_tour.XXXXXX)
trap 'rm -rf "$work"' EXIT
tree="$work/tree"
mkdir -p "$tree"
(cd "$src" && git ls-files -z | xargs -0 cp --parents -t "$tree") || { echo "FAIL: cannot copy the source tree"; exit 1; }
ln -s "$build" "$tree/build"
git -C "$tree" init -q && git -C "$tree" add -A &&
  git -C "$tree" -c user.name=tour -c user.email=tour@localhost commit -qm tour || { echo "FAIL: git"; exit 1; }

failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
n=0
run() {  # COMMAND: runs it in the tree with the README's PATH, checks its exit code and output
  local cmd=$1 expected=0
  [[ $cmd =~ \#\ *exit\ ([0-9]+) ]] && expected=${BASH_REMATCH[1]}
  n=$((n + 1))
  local log="$work/$n.log"
  (cd "$tree" && eval "$path_line" && bash -c "$cmd") > "$log" 2>&1
  local got=$?
  echo "[$got] $cmd"
  [[ $got == "$expected" ]] || fail "exit $got (expected $expected): $cmd"$'\n'"$(tail -5 "$log")"
  if grep -qE 'Traceback \(most recent call last\)|what\(\):|terminate called' "$log"; then
    fail "crashed: $cmd"$'\n'"$(grep -m3 -E 'Traceback|what\(\)|terminate called' "$log")"
  fi
}

for cmd in "${tour[@]}"; do run "$cmd"; done

# The examples of `sbw --help`.
mapfile -t examples < <("$sbw" --help | awk '/^Examples/ { on = 1; next } on && /^  sbw / { sub(/^  /, ""); print } on && /^$/ { exit }')
((${#examples[@]} >= 3)) || fail "sbw --help lists ${#examples[@]} examples"
for cmd in "${examples[@]}"; do run "$cmd"; done

status=$(git -C "$tree" status --porcelain)
[[ -z $status ]] || fail "the commands left files in the source tree:"$'\n'"$status"
running=$(find "$tree/runs" -name RUNNING 2> /dev/null)
[[ -z $running ]] || fail "a RUNNING file was left behind: $running"

if ((failures > 0)); then
  echo "tour: $failures of $n commands or checks failed"
  exit 1
fi
echo "tour: all $n commands of the README's tour and of sbw --help ran as documented"
