#!/usr/bin/env bash
# Checks that a change leaves every matcher's output bit for bit the same:
# runs every registered matcher at its defaults on Middlebury v2 Tsukuba and
# 2003 Teddy at quarter size and writes the maps (PFM) and their md5 sums to
# OUT_DIR/md5.txt. Run it with the binaries before and after the change and
# compare: `diff BEFORE/md5.txt AFTER/md5.txt` is empty when nothing changed.
#   scripts/matcher-fingerprints.sh build/bin/thirdeye out/fingerprints-after
# The data root is $THIRDEYE_DATA (default: ../shared/data beside the repository).
set -euo pipefail
bin=${1:?usage: matcher-fingerprints.sh THIRDEYE_BIN OUT_DIR}
out=${2:?usage: matcher-fingerprints.sh THIRDEYE_BIN OUT_DIR}
repo=$(cd "$(dirname "$0")/.." && pwd)
mb=${THIRDEYE_DATA:-$repo/../shared/data}/middlebury
for f in "$mb/v2/tsukuba/imL.png" "$mb/2003-quarter/teddy/im2.png"; do
  [ -f "$f" ] || { echo "error: $f not found (set THIRDEYE_DATA to the data root)" >&2; exit 1; }
done
mkdir -p "$out"
: >"$out/md5.txt"
for algo in $("$bin" list --json | python3 -c 'import json,sys; print(" ".join(m["name"] for m in json.load(sys.stdin)))'); do
  "$bin" match --algo "$algo" --left "$mb/v2/tsukuba/imL.png" --right "$mb/v2/tsukuba/imR.png" \
    --max-disp 15 --out "$out/tsukuba-$algo.pfm" >/dev/null 2>&1
  "$bin" match --algo "$algo" --left "$mb/2003-quarter/teddy/im2.png" \
    --right "$mb/2003-quarter/teddy/im6.png" --max-disp 59 --out "$out/teddy-$algo.pfm" >/dev/null 2>&1
  (cd "$out" && md5sum "tsukuba-$algo.pfm" "teddy-$algo.pfm") >>"$out/md5.txt"
done
cat "$out/md5.txt"
