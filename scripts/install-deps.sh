#!/usr/bin/env bash
# Installs every Debian package ipp needs to build, test and run. Idempotent:
# prints nothing and touches nothing when all packages are already present.
set -euo pipefail

# Each is used by the build, the tests or the scripts; libqhull-dev only so
# that MuJoCo's CMake package configuration loads.
packages=(
  build-essential cmake ninja-build pkg-config git clang-format
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libeigen3-dev liboctomap-dev libmujoco-dev libqhull-dev libosmesa6-dev
  libspdlog-dev libfmt-dev libgtest-dev
  libnanoflann-dev libcli11-dev libyaml-cpp-dev nlohmann-json3-dev
  libssl-dev openssl
  python3-grpcio python3-protobuf python3-matplotlib python3-numpy
)

missing=()
for pkg in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  if ! command -v sudo >/dev/null; then
    echo "install-deps: missing ${missing[*]}; installing them takes root:" \
      "run this as root (su -c $0) or install sudo" >&2
    exit 1
  fi
  sudo_cmd=(sudo)
fi

echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
