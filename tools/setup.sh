#!/usr/bin/env bash
# Installs every Debian 12 package skelgi needs to build, test and run.
# Non-interactive, idempotent, and quick when everything is already present.
# --bench also creates tools/bench/.venv with the Python peers of the skeleton benchmarks (numpy, scipy,
# edt, scikit-image from PyPI; tools/bench/compare_peers.py and compare_edt.py use it).
set -euo pipefail

BENCH=0
for arg in "$@"; do
  case "$arg" in
    --bench) BENCH=1 ;;
    *) echo "setup: unknown option '$arg' (expected --bench)" >&2; exit 2 ;;
  esac
done

bench_venv() {
  [ "$BENCH" -eq 1 ] || return 0
  local venv
  venv="$(cd "$(dirname "$0")" && pwd)/bench/.venv"
  if [ -x "$venv/bin/python" ] && "$venv/bin/python" -c "import numpy, scipy, edt, skimage" 2>/dev/null; then
    echo "setup: bench venv present ($venv)"
    return 0
  fi
  echo "setup: creating the bench venv ($venv)"
  python3 -m venv "$venv"
  "$venv/bin/python" -m pip install --quiet numpy scipy edt scikit-image
}

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  glslang-tools spirv-tools
  libvulkan-dev vulkan-tools mesa-vulkan-drivers vulkan-validationlayers
  libglfw3-dev libglm-dev libstb-dev libtinygltf-dev libtinyobjloader-dev
  libembree-dev libgtest-dev libgmock-dev nlohmann-json3-dev libcli11-dev libfmt-dev libimgui-dev
  xvfb xauth
  python3 python3-venv
  clang libclang-rt-14-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  bench_venv
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO="sudo"
fi

echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
bench_venv
echo "setup: done"
