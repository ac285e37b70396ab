#!/usr/bin/env bash
# The default main job: the thesis's CT8 lifelong curriculum (Ch.5, Table 5.1) with every method
# for one seed, ending with the thesis-style table (a few minutes on 2 cores). Pass other `run`
# options to change it, e.g. `bash scripts/main_job.sh --seeds 3`.
set -euo pipefail
cd "$(dirname "$0")/.."
NM=build/src/neuromod
OUT=runs/ct8-$(date +%Y%m%d-%H%M%S)
echo "== CT8: a depth-3 CT-graph with 8 goal leaves; the optimal episode for goal 5 =="
ACTIONS=$($NM env ctgraph --goal 5 --info | grep -o '"optimal_actions":\[[0-9,]*\]' | sed 's/.*\[//; s/\]//')
$NM env ctgraph --goal 5 --actions "$ACTIONS" --jsonl
echo "== lifelong learning of the 8 tasks: mask-blc, mask-lc, mask-ri, ewc-mh, ppo, ste =="
$NM run ct8 --method mask-blc,mask-lc,mask-ri,ewc-mh,ppo,ste --seeds 1 --threads 2 --out "$OUT" "$@"
echo "run directory: $OUT (report.md, plots/*.png, <method>/seed0/{summary.json,eval.csv,train.csv})"
