#!/usr/bin/env bash
# The default main job: a CT-graph demonstration (CT8 configuration of thesis Ch.5).
set -euo pipefail
cd "$(dirname "$0")/.."
NM=build/src/neuromod
mkdir -p out
echo "== CT8 environment (depth 3, goal leaf 5) =="
$NM env ctgraph --goal 5 --info
echo "== the optimal action sequence for goal 5, stepped =="
ACTIONS=$($NM env ctgraph --goal 5 --info | grep -o '"optimal_actions":\[[0-9,]*\]' | sed 's/.*\[//; s/\]//')
$NM env ctgraph --goal 5 --actions "$ACTIONS" --jsonl
echo "== a random policy for 40 steps =="
$NM env ctgraph --goal 5 --actions "$(for i in $(seq 40); do echo -n "$((RANDOM % 3)),"; done | sed 's/,$//')" --jsonl | tail -n 12
$NM env ctgraph --render out/ct8_images.png
echo "wrote out/ct8_images.png (the 18 images of the CT8 dataset)"
