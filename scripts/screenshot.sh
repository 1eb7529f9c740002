#!/usr/bin/env bash
# Renders the workbench under Xvfb and saves two pictures: the app's own screenshot
# (`knotwork gui --screenshot`) and a capture of the whole X screen (import -window root).
# Needs: xvfb xauth imagemagick and the run-time libraries of design.md (libx11-xcb1
# libxcursor1 libxi6 libxkbcommon-x11-0 libgl1-mesa-dri libegl1 libvulkan1 mesa-vulkan-drivers).
# Usage: scripts/screenshot.sh [OUT_DIR] [-- extra knotwork gui args]
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-target/screenshots}"
shift || true
[ "${1:-}" = "--" ] && shift
mkdir -p "$out"
cargo build --bin knotwork
bin=target/debug/knotwork
app_png="$out/workbench.png"
root_png="$out/screen.png"
rm -f "$app_png" "$root_png"
# 1. The app's own screenshot (ViewportCommand::Screenshot), then it exits by itself.
xvfb-run -a -s '-screen 0 1400x900x24' "$bin" gui --screenshot "$app_png" "$@"
# 2. The real window on the X screen, as a person would see it.
xvfb-run -a -s '-screen 0 1400x900x24' bash -c '
  "$0" gui "${@:2}" &
  pid=$!
  sleep "${SHOT_WAIT:-6}"
  import -window root "$1"
  kill "$pid"
' "$bin" "$root_png" "$@"
ls -l "$app_png" "$root_png"
