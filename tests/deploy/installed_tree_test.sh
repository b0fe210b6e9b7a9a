#!/usr/bin/env bash
# Installs the build into a fresh prefix, as docker/Dockerfile does into
# /opt/ipp, and uses it from there: the server checks the deployment's
# settings, and a short mission runs from the installed mission file (which
# must find its world) with the installed ipp-server beside the CLI, and the
# Python example explores with stubs generated from the installed contract.
# Usage: installed_tree_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
source=$2
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT

cmake --install "$build" --prefix "$prefix" >/dev/null
"$prefix/bin/ipp-server" --check-config --config "$source/deploy/kubernetes/server.yaml"
# Nothing from the build tree on the way: the mission must find ipp-server
# beside the installed CLI.
env -i PATH=/usr/bin:/bin HOME="$prefix" "$prefix/bin/ipp" mission run \
  "$prefix/share/ipp/missions/maze-exploration.yaml" --duration-s 4 --out "$prefix/results"
python3 - "$prefix" <<'CHECK'
import json, sys
prefix = sys.argv[1]
summary = json.load(open(f"{prefix}/results/summary.json"))
assert summary["scene"] == f"{prefix}/share/ipp/worlds/maze.xml", summary["scene"]
assert summary["failure"] is None, summary["failure"]
assert abs(summary["sim_time_s"] - 4) < 0.01 and summary["frames_sent"] > 0, summary
CHECK
stubs="$prefix/stubs"
mkdir -p "$stubs"
protoc -I"$prefix/share/ipp/proto" --python_out="$stubs" --grpc_out="$stubs" \
  --plugin=protoc-gen-grpc="$(command -v grpc_python_plugin)" "$prefix"/share/ipp/proto/ipp/v1/*.proto
/usr/bin/python3 "$prefix/share/ipp/examples/python/explore_room.py" --stubs "$stubs" \
  --server-binary "$prefix/bin/ipp-server" --segments 2 >/dev/null
echo "installed tree: serves the deployment's settings, flies a mission and a Python client from $prefix"
