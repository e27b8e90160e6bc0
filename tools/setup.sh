#!/usr/bin/env bash
# Installs the Debian packages agridem needs, only those that are missing (quick the second
# time). Debian 12 (bookworm) or later. Runs apt-get through sudo when not root.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libbullet-dev libassimp-dev libhdf5-dev libyaml-cpp-dev libcli11-dev
  libgtest-dev libbenchmark-dev
  libopenmpi-dev openmpi-bin libnlopt-cxx-dev
  python3 python3-numpy python3-matplotlib python3-h5py python3-pandas python3-pytest
  time
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages are installed"
  exit 0
fi

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
