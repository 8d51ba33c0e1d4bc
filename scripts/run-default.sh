#!/usr/bin/env bash
# The README's main job: installs, builds, and runs the shipped default
# experiment, configs/quick.yaml: the study's three lighting cases rendered
# small with exact ground truth, every registered matcher, Table 1 and the
# validation of the prediction error. Results go to out/quick/ (index.html,
# table1.md, ...). Extra arguments go to `thirdeye run` (e.g. --jobs 4).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
build/bin/thirdeye run configs/quick.yaml --out out/quick "$@"
