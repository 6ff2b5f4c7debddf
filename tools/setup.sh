#!/usr/bin/env bash
# Installs every Debian 12 package skelgi needs to build, test and run.
# Non-interactive, idempotent, and quick when everything is already present.
set -euo pipefail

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
echo "setup: done"
