#!/usr/bin/env bash
# Installs what is missing, builds ipp (Release, warnings as errors) into
# build/ and runs every test. This is the README's test command.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
# Tests on even where build/ was configured without them (as the image is).
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DIPP_WERROR=ON -DIPP_BUILD_TESTS=ON >/dev/null
cmake --build build
ctest --test-dir build --output-on-failure --no-tests=error -j "$(nproc)"
