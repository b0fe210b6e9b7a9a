#!/usr/bin/env bash
# The README's main job: installs what is missing, builds ipp and flies a
# simulated mission end to end (a local ipp-server is started and stopped by
# `ipp mission run`). With no argument: three simulated minutes of maze
# exploration into results/quick-start/ of the checkout. Otherwise the
# arguments go to `ipp mission run` as they are, paths taken from where the
# script is run, e.g.
#   scripts/run-mission.sh missions/city-reconstruction.yaml --duration-s 600
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"

"$repo/scripts/install-deps.sh"
cmake -S "$repo" -B "$repo/build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$repo/build" --target ipp ipp-server

if [[ $# -eq 0 ]]; then
  set -- "$repo/missions/maze-exploration.yaml" --duration-s 180 --out "$repo/results/quick-start"
fi
exec "$repo/build/bin/ipp" mission run "$@"
