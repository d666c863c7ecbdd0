#!/usr/bin/env bash
# The main job on the default content: the default trainer points at the valve wheel of the
# default scenario with a gesture synthesized from the default gesture database.
# Usage: tools/demo.sh path/to/deixis
set -euo pipefail
deixis=$1
mkdir -p out
"$deixis" plugins
"$deixis" point --scenario content/scenarios/default.json --target valve_wheel \
  --json --out out/point.glb --render out/point.png
echo "demo: wrote out/point.glb (the gesture as a glTF animation) and out/point.png (its stroke frame)"
