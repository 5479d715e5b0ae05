#!/bin/sh
# Slider-to-first-pass latency of `lustre watch --serve`: moves one slider N times through
# POST /set (as the page does), one move every 2.5 s, and prints the watch's own figure
# ("first pass N ms after the change": from the move's arrival to the first pass being on the
# page) for each move, then the median.
#   benches/preview/slider_latency.sh SCENE PATH VALUE... [-- WATCH-ARGS...]
# e.g. benches/preview/slider_latency.sh scenes/fig6_weave.lua shapes[1].frame_map.bulge 30 35 40 25 30
set -eu
scene=$1 path=$2; shift 2
values=""
while [ $# -gt 0 ] && [ "$1" != "--" ]; do values="$values $1"; shift; done
[ $# -gt 0 ] && shift
port=${PORT:-8813}
log=$(mktemp)
target/release/lustre watch "$scene" -o "$(mktemp -d)/out.exr" --serve "$port" "$@" >"$log" 2>&1 &
pid=$!
trap 'kill $pid 2>/dev/null; rm -f "$log"' EXIT
until grep -q "^done:" "$log"; do sleep 0.5; done
start=$(grep -c "\] first pass [0-9]* ms after" "$log")
full0=$(grep -c "full bake on the page" "$log" || true)
for v in $values; do
  curl -s -X POST -H 'Content-Type: application/json' \
    -d "{\"path\":\"$path\",\"value\":$v}" "localhost:$port/set" >/dev/null
  sleep 2.5
done
grep "\] first pass [0-9]* ms after" "$log" | tail -n +"$((start + 1))" | sed 's/.*first pass \([0-9]*\) ms.*/\1/' |
  sort -n | awk '{a[NR]=$1; printf "%s ms\n", $1} END {print "median " a[int((NR+1)/2)] " ms of " NR}'
# After a coarse first look (a big Lua map, a Kirchhoff table of one realization): the full one.
if [ "$(grep -c "full bake on the page" "$log" || true)" -gt "$full0" ]; then
  echo "full bake on the page:"
  grep "full bake on the page" "$log" | tail -n +"$((full0 + 1))" | sed 's/.* \([0-9]*\) ms after the change.*/\1/' |
    sort -n | awk '{a[NR]=$1; printf "%s ms\n", $1} END {print "median " a[int((NR+1)/2)] " ms of " NR}'
fi
grep "rebuilt:\|coarse bake:" "$log" | tail -3
