#!/usr/bin/env bash
# Error against time for the shipped scenes: RMSE to a high-spp reference over a ladder of
# sample counts, per sampling strategy (MIS, BRDF sampling only, light sampling only), per
# Kirchhoff table resolution and per bake resolution of Lua frame maps. Writes
# benches/error_time/out/errors.csv (a copy of one run is committed as benches/error_time/errors.csv); then `python3 benches/error_time/plot.py` draws the plots.
#
#   bash benches/error_time/run.sh            # 256×192, ladder 1…256 spp, references at 4096 spp
#   SIZE="--width 128 --height 96" LADDER=1,4,16 REF=256 bash benches/error_time/run.sh   # quick
#
# Run it on a quiet machine: it times renders (the fastest of --repeats counts).
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
L=target/release/lustre
OUT=benches/error_time/out
mkdir -p "$OUT"
CSV="$OUT/errors.csv"
rm -f "$CSV"
SIZE=${SIZE:-"--width 256 --height 192"}
LADDER=${LADDER:-1,2,4,8,16,32,64,128,256}
REF=${REF:-4096}
REPEATS=${REPEATS:-3}
STRATEGIES=(--variant 'mis:integrator.strategy="mis"'
            --variant 'brdf:integrator.strategy="brdf"'
            --variant 'light:integrator.strategy="light"')
bench() { $L bench "$@" $SIZE --ladder "$LADDER" --reference-spp "$REF" --repeats "$REPEATS" --csv "$CSV"; }

for s in spheres metal fig5_stripes fig6_weave grating; do
  bench "scenes/$s.lua" --study strategy "${STRATEGIES[@]}"
done
# Kirchhoff table resolution (cells = {theta, phi}); the reference uses the shipped cells.
bench scenes/grating.lua --study cells \
  --variant 'cells 8x24:materials.cd.cells={8,24}' \
  --variant 'cells 12x36:materials.cd.cells={12,36}' \
  --variant 'cells 24x72:materials.cd.cells={24,72}'
bench scenes/fig6_weave.lua --study cells \
  --variant 'cells 8x32:materials.silk.cells={8,32};materials.steel.cells={8,32}' \
  --variant 'cells 12x48:materials.silk.cells={12,48};materials.steel.cells={12,48}' \
  --variant 'cells 24x96:materials.silk.cells={24,96};materials.steel.cells={24,96}'
# Bake resolution of the Lua frame map (grating: grooves along circles), against exact
# evaluation in the reference.
bench scenes/grating.lua --study bake --reference-set 'shapes[2].frame_map.mode="exact"' \
  --variant 'bake 64:shapes[2].frame_map.resolution=64' \
  --variant 'bake 256:shapes[2].frame_map.resolution=256' \
  --variant 'bake 1024:shapes[2].frame_map.resolution=1024' \
  --variant 'exact:shapes[2].frame_map.mode="exact"'
echo "wrote $CSV"
