#!/usr/bin/env bash
# Lint: every C++ file git tracks has the project's format (.clang-format),
# and every source file of components/ passes the static checks of
# .clang-tidy (each one justified there), compiled as in BUILD_DIR.
# Exit 0: clean; 1: findings (listed). Run by scripts/test.sh.
# Usage: scripts/lint.sh [--format | --tidy] [BUILD_DIR]   (default both, build/)
set -uo pipefail
cd "$(dirname "$0")/.."
what=both
case ${1:-} in --format) what=format; shift ;; --tidy) what=tidy; shift ;; esac
build=${1:-build}
for tool in clang-format clang-tidy; do
  command -v $tool > /dev/null || { echo "lint: $tool is not installed (scripts/setup.sh installs it)"; exit 1; }
done
status=0

if [[ $what != tidy ]]; then
  mapfile -t unformatted < <(git ls-files '*.h' '*.cc' | while read -r f; do
    clang-format --style=file "$f" | cmp -s - "$f" || echo "$f"
  done)
  if ((${#unformatted[@]} > 0)); then
    echo "lint: ${#unformatted[@]} files are not formatted (clang-format -i FILE, or see: clang-format FILE | diff FILE -):"
    printf '  %s\n' "${unformatted[@]}"
    status=1
  else
    echo "lint: format: $(git ls-files '*.h' '*.cc' | wc -l) files formatted"
  fi
fi

if [[ $what != format ]]; then
  [[ -f $build/compile_commands.json ]] || { echo "lint: no $build/compile_commands.json (build first)"; exit 1; }
  mapfile -t sources < <(git ls-files 'components/*.cc' | grep -v '_test\.cc$')
  out=$(mktemp)
  # Two at a time (the machine's cores); a file's findings stay together.
  printf '%s\n' "${sources[@]}" |
    xargs -P "$(nproc)" -I{} sh -c 'r=$(clang-tidy -p "$0" --quiet "$1" 2>&1) || printf "%s\n" "$r"' "$build" {} > "$out"
  if grep -q 'error:\|warning:' "$out"; then
    echo "lint: clang-tidy findings (.clang-tidy says why each check is on):"
    grep -A3 'error:\|warning:' "$out"
    status=1
  else
    echo "lint: clang-tidy: ${#sources[@]} source files pass the checks of .clang-tidy"
  fi
  rm -f "$out"
fi
exit $status
