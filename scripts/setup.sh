#!/usr/bin/env bash
# Installs every Debian 12 package vild needs and makes OpenBLAS (pthread) the BLAS behind LibTorch.
# Idempotent: when everything is present it changes nothing and prints one line.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libtorch-dev libopenblas0-pthread libopenblas-pthread-dev
  libmujoco-dev libqhull-dev libbox2d-dev
  libhdf5-dev libcli11-dev nlohmann-json3-dev libyaml-cpp-dev
  libgtest-dev libgmock-dev libbenchmark-dev libgoogle-perftools-dev
  libopenmpi-dev openmpi-bin                  # sweeps across the ranks of an mpirun (CMake VILD_MPI)
  pybind11-dev python3-dev python3-numpy python3-pytest  # the Python module (CMake VILD_PYTHON) and its tests
  chromium fonts-liberation python3-websocket python3-crc32c  # tests: the report in a browser; TensorBoard checksums
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# LibTorch links libblas.so.3 / liblapack.so.3: point both alternatives at OpenBLAS (pthread build).
arch_dir="/usr/lib/$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || echo x86_64-linux-gnu)"
for lib in libblas.so.3 liblapack.so.3; do
  alt="${lib}-$(basename "$arch_dir")"
  target="$arch_dir/openblas-pthread/$lib"
  if [ -e "$target" ]; then
    current=$(update-alternatives --query "$alt" 2>/dev/null | awk '/^Value:/ {print $2}')
    if [ "$current" != "$target" ]; then
      $SUDO update-alternatives --set "$alt" "$target" >/dev/null
      echo "setup: $alt -> $target"
    fi
  fi
done

echo "setup: all ${#PACKAGES[@]} packages present; BLAS = OpenBLAS (pthread)"
