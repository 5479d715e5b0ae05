#!/bin/sh
# Edit-to-first-pass latency of `lustre watch` for a scene whose edit re-bakes a Lua map:
# edits the line `local FREQ = N` of a copy of SCENE (default benches/preview/colormap1024.lua,
# a 1024² Lua colour map) N times, one edit every 4 s, and prints the watch's own figures
# ("first pass N ms after the change", and "full bake in … N ms after the change" when a coarse
# bake came first) for each edit, then the medians.
#   benches/preview/bake_latency.sh [SCENE] [EDITS] [-- WATCH-ARGS...]
set -eu
scene=${1:-benches/preview/colormap1024.lua}
edits=${2:-5}
[ $# -gt 2 ] && shift 3 || shift $#
dir=$(mktemp -d)
cp "$scene" "$dir/scene.lua"
log="$dir/log"
target/release/lustre watch "$dir/scene.lua" -o "$dir/out.exr" "$@" >"$log" 2>&1 &
pid=$!
trap 'kill $pid 2>/dev/null; rm -rf "$dir"' EXIT
until grep -q "^done:" "$log"; do sleep 0.5; done
start=$(grep -c "\] first pass [0-9]* ms after" "$log")
i=0
while [ $i -lt "$edits" ]; do
  i=$((i + 1))
  sed "s/^local FREQ = .*/local FREQ = $((40 + i))/" "$scene" >"$dir/new.lua"
  mv "$dir/new.lua" "$dir/scene.lua"
  sleep 4
done
echo "first pass:"
grep "\] first pass [0-9]* ms after" "$log" | tail -n +"$((start + 1))" | sed 's/.*first pass \([0-9]*\) ms.*/\1/' |
  sort -n | awk '{a[NR]=$1; printf "  %s ms\n", $1} END {print "  median " a[int((NR+1)/2)] " ms of " NR}'
if grep -q "full bake on the page" "$log"; then
  echo "full bake on the page:"
  grep "full bake on the page" "$log" | tail -n +2 | sed 's/.* \([0-9]*\) ms after the change.*/\1/' |
    sort -n | awk '{a[NR]=$1; printf "  %s ms\n", $1} END {print "  median " a[int((NR+1)/2)] " ms of " NR}'
fi
grep "rebuilt:\|coarse bake:" "$log" | tail -3
