#!/usr/bin/env bash
# The README's main job: installs what is missing, builds ipp and flies a
# simulated mission end to end (a local ipp-server is started and stopped by
# `ipp mission run`). With no argument: three simulated minutes of maze
# exploration into results/quick-start/. Otherwise the arguments go to
# `ipp mission run` as they are, e.g.
#   scripts/run-mission.sh missions/city-reconstruction.yaml --duration-s 600
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --target ipp ipp-server

if [[ $# -eq 0 ]]; then
  set -- missions/maze-exploration.yaml --duration-s 180 --out results/quick-start
fi
exec build/bin/ipp mission run "$@"
