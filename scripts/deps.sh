#!/usr/bin/env bash
# Installs everything SDS needs to build and test on Debian 12 (idempotent).
set -euo pipefail
PKGS=(
  build-essential cmake ninja-build git python3
  antlr4 libantlr4-runtime-dev
  llvm-19 llvm-19-dev clang-19 libclang-rt-19-dev
  libeigen3-dev catch2 libcli11-dev libfmt-dev nlohmann-json3-dev libbenchmark-dev
  libcairo2-dev pkg-config
  libtet1.5-dev  # TetGen: the 3D embryos (runtime/topology3d/embryo3d.cpp)
  libcgal-dev
  blender  # headless second reader of the surface PLY files (tests/surface, blender -b --python)
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO=sudo
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update
  $SUDO apt-get install -y "${missing[@]}"
fi
