#!/usr/bin/env bash
# Installs every Debian package seil builds against, then configures and builds build/seil.
# Idempotent: a second run only rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev libmujoco-dev libqhull-dev libhdf5-dev
  libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libgoogle-perftools-dev libopenblas-dev
  libtorch-dev
  libegl-dev libegl-mesa0 libgl-dev libosmesa6-dev
  libglfw3-dev libevdev-dev xvfb  # seil teleop: the live window, gamepads; its tests run the window under Xvfb
  libpng-dev libgif-dev zlib1g-dev libnanoflann-dev
  python3-matplotlib clang-format
  python3-dev python3-numpy python3-torch pybind11-dev python3-pytest  # the seil Python module
  libwebsocketpp-dev libasio-dev libmsgpack-cxx-dev python3-websockets python3-msgpack  # seil serve and its tests
  slurm-wlm munge libgloo-dev
  clang libclang-rt-14-dev  # scripts/sanitize.sh and scripts/fuzz.sh: the sanitizers and libFuzzer
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

BUILD_TYPE=${SEIL_BUILD_TYPE:-Release}
cmake -S . -B build -DCMAKE_BUILD_TYPE="$BUILD_TYPE" >/dev/null
cmake --build build -j"$(nproc)" "$@"
