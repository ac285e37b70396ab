#!/usr/bin/env bash
# Installs what is missing, builds, and runs the default main job.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
exec bash scripts/main_job.sh "$@"
