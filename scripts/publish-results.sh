#!/usr/bin/env bash
# Copies the report of a finished run into results/<name>/ for the repository:
# plan, job records and run metadata (so `thirdeye report results/<name>`
# regenerates every table), the tables, plots, index.html and the example
# images, but not the rendered frames, disparity maps or logs.
#   scripts/publish-results.sh out/quick results/quick
set -euo pipefail
src=${1:?usage: publish-results.sh RUN_DIR DEST}
dest=${2:?usage: publish-results.sh RUN_DIR DEST}
[ -f "$src/plan.json" ] || { echo "error: $src is not a run directory (no plan.json)" >&2; exit 1; }
rm -rf "$dest"
mkdir -p "$dest"
for item in plan.json jobs runs plots examples index.html summary.json frames.csv timing.csv \
            failures.md table1.md table1.csv table1.tex ground_truth.md ground_truth.csv \
            validation.md validation.csv variants.md variants.csv disagreement.md disagreement.csv \
            calibration.md calibration.csv; do
  [ -e "$src/$item" ] && cp -r "$src/$item" "$dest/"
done
# Committed records name no machine: paths under the data root become relative
# to it, paths under the repository relative to the repository, and the run's
# output directory is written as its destination.
repo=$(cd "$(dirname "$0")/.." && pwd)
data=$(cd "${THIRDEYE_DATA:-$repo/../shared/data}" 2>/dev/null && pwd || echo "")
out=$(cd "$src" && pwd)
python3 - "$dest" "$repo" "$data" "$out" <<'PY'
import pathlib, re, sys
dest, repo, data, out = sys.argv[1:5]
files = [pathlib.Path(dest) / "plan.json"] + sorted((pathlib.Path(dest) / "runs").glob("*.json"))
for f in files:
    if not f.exists():
        continue
    text = f.read_text()
    if data:
        # The data root given on the command line is written as the README's.
        text = text.replace("--data " + data, "--data ../shared/data")
        text = text.replace(data + "/", "")
    text = text.replace(out, dest).replace(repo + "/", "")
    # Records of runs made before the runner named the program by its file
    # name: its directory is the machine's.
    text = re.sub(r'"command": "[^" ]*/(thirdeye) ', r'"command": "\1 ', text)
    f.write_text(text)
PY
du -sh "$dest"
