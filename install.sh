#!/usr/bin/env bash
# Installs exactly the Debian 12 packages stwp needs that are missing. Idempotent.
set -euo pipefail
PKGS=(build-essential cmake ninja-build pkg-config git python3
      libeigen3-dev libceres-dev libgoogle-glog-dev libgflags-dev libsuitesparse-dev
      libcgal-dev libgmp-dev libmpfr-dev coinor-libipopt-dev
      libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev
      libyaml-cpp-dev libpng-dev zlib1g-dev librsvg2-bin imagemagick
      clang libclang-rt-14-dev llvm)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install.sh: all ${#PKGS[@]} packages present"
  exit 0
fi
echo "install.sh: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
