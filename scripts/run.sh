#!/usr/bin/env bash
# Opens the meshseg window (the main job) on assets/genus4.obj, or on the mesh given:
#   scripts/run.sh [MESH [TEXTURE]]
# Installs the run-time libraries the window needs when they are missing (the Vulkan
# loader, Mesa's Vulkan drivers including lavapipe, the X11 client libraries that winit
# loads), then builds and runs the release binary.
set -euo pipefail
cd "$(dirname "$0")/.."

need=()
for pkg in libvulkan1 mesa-vulkan-drivers libx11-6 libxcursor1 libxrandr2 libxi6 libxkbcommon-x11-0; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need+=("$pkg")
done
if [ ${#need[@]} -gt 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "installing ${need[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need[@]}"
fi
exec cargo run --release -p meshseg --bin meshseg -- "$@"
