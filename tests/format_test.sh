#!/usr/bin/env bash
# Every C++ file in git is clang-formatted (.clang-format): DESIGN.md §8.
# Usage: bash tests/format_test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
else  # a source tarball
  mapfile -t files < <(find api server sim tests -name '*.cpp' -o -name '*.hpp')
fi
if ! out=$(clang-format --dry-run -Werror "${files[@]}" 2>&1); then
  echo "$out" | grep 'error:' | cut -d: -f1 | sort -u | sed 's/^/not clang-formatted: /'
  echo "fix with: clang-format -i FILE"
  exit 1
fi
echo "${#files[@]} files clang-formatted"
