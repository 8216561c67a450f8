#!/usr/bin/env bash
# Installs the Debian packages vesicle needs (as root, non-interactive); a no-op when all are there.
set -euo pipefail
pkgs=(build-essential cmake pkg-config petsc-dev libhypre-dev libhdf5-openmpi-dev openmpi-bin libfftw3-dev
      python3 python3-numpy python3-h5py python3-matplotlib python3-scipy slepc-dev)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "setup: installing ${missing[*]}" >&2
sudo=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: run as root: apt-get install ${missing[*]}" >&2; exit 1; }
  sudo=sudo
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
