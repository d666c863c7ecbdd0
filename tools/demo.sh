#!/usr/bin/env bash
# The main job on the default content. Usage: tools/demo.sh path/to/deixis
set -euo pipefail
deixis=$1
mkdir -p out
"$deixis" plugins
"$deixis" info content/characters/trainer.glb
