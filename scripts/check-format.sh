#!/usr/bin/env bash
# Fails when a tracked C++ or proto file differs from .clang-format's style.
set -euo pipefail
cd "$(dirname "$0")/.."

mapfile -t files < <(git ls-files '*.cpp' '*.h' '*.proto')
# Outside a git checkout the list is empty, and clang-format would check
# its empty input and pass.
if [[ ${#files[@]} -eq 0 ]]; then
  echo "check-format: no tracked files found (not a git checkout?)" >&2
  exit 1
fi
clang-format --dry-run --Werror "${files[@]}"
echo "clang-format: ${#files[@]} files clean"
