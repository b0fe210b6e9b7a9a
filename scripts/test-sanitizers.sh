#!/usr/bin/env bash
# Builds the unit tests and the tests of mutated requests with
# AddressSanitizer and UndefinedBehaviorSanitizer into build-asan/ and runs
# them.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIPP_SANITIZE=ON -DIPP_WERROR=ON \
  >/dev/null
mapfile -t targets < <(grep -oE '^add_executable\([a-z_]*_(unit|fuzz)_tests' tests/CMakeLists.txt |
  sed 's/add_executable(//')
# Renamed targets or labels would otherwise build and run nothing, and pass.
if [[ ${#targets[@]} -lt 2 ]]; then
  echo "test-sanitizers: found ${#targets[@]} unit or fuzz test targets in tests/CMakeLists.txt" >&2
  exit 1
fi
cmake --build build-asan --target "${targets[@]}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Quoted within the options, which break at spaces, colons and commas.
export LSAN_OPTIONS="suppressions='$PWD/tests/lsan.supp':print_suppressions=0"
ctest --test-dir build-asan --output-on-failure --no-tests=error -j "$(nproc)" -L "^(unit|fuzz)$"
