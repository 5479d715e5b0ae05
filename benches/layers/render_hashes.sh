#!/usr/bin/env bash
# Hashes the renders of every shipped scene at a fixed seed, so a refactor can show that it
# changes no pixel: run it before and after and diff the output.
#   benches/layers/render_hashes.sh [LUSTRE_BIN] > hashes.txt
# Each scene is rendered small (160x120, 4 spp, seed 7) to a linear EXR, and with the AOVs.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin="${1:-target/release/lustre}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
for scene in scenes/*.lua; do
  name="$(basename "$scene" .lua)"
  "$bin" render "$scene" --width 160 --height 120 --spp 4 --seed 7 --quiet \
    --aov tangent,normal,uv,albedo -o "$out/$name.exr" >/dev/null
  for f in "$out/$name".*exr; do
    printf '%s  %s\n' "$(sha256sum < "$f" | cut -c1-16)" "$(basename "$f")"
  done
done
