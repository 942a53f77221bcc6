#!/usr/bin/env bash
# Installs the Debian 12 packages Specula needs. Idempotent: asks apt only for
# what is missing, and runs `apt-get update` only when something is.
set -euo pipefail
PACKAGES=(
  build-essential cmake pkg-config git
  libopenscenegraph-dev openscenegraph
  libembree-dev libtbb-dev
  libopenimageio-dev openimageio-tools
  nlohmann-json3-dev
  # core/scene/sandbox.cpp: the loader worker's seccomp filter.
  libseccomp-dev
  libgtest-dev libbenchmark-dev
  libimgui-dev libglfw3-dev libgl1-mesa-dev libgl1-mesa-dri
  xvfb xauth
  zlib1g-dev
  # dist/: frames, sweeps over MPI ranks (--distributed); the build works without them.
  libopenmpi-dev openmpi-bin
  # tests/povray_test.cpp: renders the export-pov output (skipped when absent).
  povray
  # scripts/ci_hardening.sh: clang for the libFuzzer build; its sanitizer and
  # libFuzzer runtimes are only "Recommends" of clang, so named here.
  clang libclang-rt-14-dev
  # scripts/check_format.sh (CI): the formatter the committed .clang-format is checked with.
  clang-format
  # The Python module (python/, pybind11), its plots and tests, and `--plot`.
  python3 python3-dev pybind11-dev python3-numpy python3-matplotlib python3-pytest
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi
echo "setup: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
