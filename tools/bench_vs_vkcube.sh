#!/usr/bin/env bash
# Offscreen render speed of deixis against vkcube, the ceiling of the same Vulkan driver, measured
# in alternation so both see the same machine load (on shared 2-core machines it varies a lot).
#   tools/bench_vs_vkcube.sh [ROUNDS] [WxH]        (needs vulkan-tools and xvfb for vkcube)
set -euo pipefail
rounds=${1:-3}
size=${2:-640x480}
width=${size%x*}
height=${size#*x}
here=$(cd "$(dirname "$0")/.." && pwd)
deixis=${DEIXIS:-$here/build/bin/deixis}
export VK_DRIVER_FILES=${VK_DRIVER_FILES:-/usr/share/vulkan/icd.d/lvp_icd.x86_64.json}
frames=600

vkcube_fps() {
  # vkcube prints nothing per frame: time N frames and 10 frames, and take the difference.
  local log
  log=$(mktemp)
  /usr/bin/time -o "$log" -f %e xvfb-run -a -s "-screen 0 1024x768x24" vkcube --c $frames --width "$width" --height "$height" >/dev/null 2>&1
  /usr/bin/time -a -o "$log" -f %e xvfb-run -a -s "-screen 0 1024x768x24" vkcube --c 10 --width "$width" --height "$height" >/dev/null 2>&1
  python3 -c "import sys; t = [float(x) for x in open(sys.argv[1]).read().split()]; print(round(($frames - 10) / max(t[0] - t[1], 1e-3), 1))" "$log"
  rm -f "$log"
}

for ((i = 1; i <= rounds; ++i)); do
  cube=$(vkcube_fps)
  ours=$("$deixis" bench render --size "$size" --frames 300 --json | python3 -c 'import json,sys; d=json.load(sys.stdin); print(round(d["fps"],1), round(d["frame_ms_median"],2))')
  echo "round $i: vkcube ${cube} fps | deixis bench render ${ours%% *} fps (median frame ${ours##* } ms)"
done
