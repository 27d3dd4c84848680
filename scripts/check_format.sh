#!/usr/bin/env bash
# Checks that every C/C++ file of the repository follows .clang-format (repository root):
# *.c, *.h, *.cpp, *.hpp under include/, tests/, ros1_wrapper/, cmake/ and bench/, except the
# cbindgen-generated include/reactive_grasp.h. Lists the files that differ and exits 1.
#
#   scripts/check_format.sh                 check (what scripts/test.sh runs)
#   scripts/check_format.sh --fix           rewrite the files in place (clang-format -i)
#   scripts/check_format.sh [--fix] DIR...  only the files under these of the folders above
#
# Environment: CLANG_FORMAT (default clang-format; .ci/run installs Debian 12's, version 14).
set -euo pipefail
cd "$(dirname "$0")/.."
clang_format="${CLANG_FORMAT:-clang-format}"
command -v "$clang_format" >/dev/null || { echo "check_format.sh: '$clang_format' not found (apt-get install clang-format)" >&2; exit 2; }
fix=0
if [ "${1:-}" = "--fix" ]; then fix=1; shift; fi
dirs=(include tests ros1_wrapper cmake bench)
if [ "$#" -gt 0 ]; then dirs=("$@"); fi
mapfile -t files < <(find "${dirs[@]}" -type f \
  \( -name '*.c' -o -name '*.h' -o -name '*.cpp' -o -name '*.hpp' \) ! -path include/reactive_grasp.h | LC_ALL=C sort)
if [ "$fix" = 1 ]; then
  "$clang_format" -i --style=file "${files[@]}"
  echo "formatted ${#files[@]} files"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  if ! "$clang_format" --style=file --dry-run -Werror "$f" >/dev/null 2>&1; then bad+=("$f"); fi
done
if [ "${#bad[@]}" -gt 0 ]; then
  printf 'not formatted (%s): %s\n' "$("$clang_format" --version)" "${bad[*]}" >&2
  echo "check_format.sh: ${#bad[@]} of ${#files[@]} files differ from .clang-format: run scripts/check_format.sh --fix" >&2
  exit 1
fi
echo "check_format.sh: ${#files[@]} files follow .clang-format"
