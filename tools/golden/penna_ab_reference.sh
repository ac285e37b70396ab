#!/usr/bin/env bash
# Runs the authors' PENN-A CT-graph training (dlpbc/penn-a 1f11e03, train_ctgraph.py, unchanged)
# with the gym / graphviz stand-ins of tools/golden/penna_shims, one worker process, no network
# drawings (-v), the reference's trial schedule (4 trials x 100 episodes) and depth-2 config.
# It writes log/train-s<seed>-depth2-p<P>-g<G>ctgraph/<date>/{summary.csv,log.txt,model/} under
# OUT_DIR. Usage:
#   tools/golden/penna_ab_reference.sh PENNA_A_CHECKOUT OUT_DIR SEED POPULATION GENERATIONS
set -euo pipefail
ref=$(readlink -f "$1"); out=$2; seed=$3; pop=$4; gens=$5
shims=$(dirname "$(readlink -f "$0")")/penna_shims
mkdir -p "$out" && cd "$out"
PYTHONPATH="$shims:$ref:$ref/ctgraphenv" exec /usr/bin/python3 "$ref/train_ctgraph.py" \
  -c "$ref/envs_config/ctgraph/graph_depth2.json" -g "$gens" -p "$pop" -e 100 -t 4 -s "$seed" -v -w 1
