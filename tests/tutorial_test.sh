#!/usr/bin/env bash
# The small version of docs/tutorial-own-rig.md, the whole chain on small
# renders: checkerboard captures of a misaligned three-camera rig, thirdeye
# calibrate, raw scene captures with the same rig, thirdeye rectify with the
# calibrated and the true rig, thirdeye run and its report. Checks that the
# calibrated rig carries the third camera's covariance into Table 1's ± calib
# column and that Table 1 from the calibrated rig is close to the true rig's.
# Usage: tutorial_test.sh THIRDEYE_BINARY SOURCE_DIR
set -euo pipefail
T=$1
SRC=$2
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
cd "$DIR"

"$T" render "$SRC/configs/tutorial/calibration.yaml" --out calib --set captures=14 \
  --set supersample=1
mkdir -p rig
"$T" calibrate --board 9x6 --square 0.04 --camera left='calib/left/*.png' \
  --camera right='calib/right/*.png' --camera third='calib/third/*.png' \
  --no-cross-validation --out rig/rig.yaml
grep -q "third_covariance:" rig/rig.yaml
"$T" render "$SRC/configs/render/daylight-small.yaml" --raw-rig calib/rig_true.yaml --frames 1 \
  --set quality.samples_per_pixel=2 --out raw
for rig in calibrated true; do
  r=rig/rig.yaml out=rectified
  if [ $rig = true ]; then r=raw/rig_true.yaml out=rectified-true; fi
  "$T" rectify --rig $r --left 'raw/left/*.png' --right 'raw/right/*.png' \
    --third 'raw/third/*.png' --max-disparity 40 --out $out
done
grep -q "third_covariance:" rectified/rig.yaml
if grep -q "third_covariance:" rectified-true/rig.yaml; then
  echo "FAIL: the true rig carries a covariance"; exit 1
fi
"$T" run "$SRC/configs/tutorial/experiment.yaml" --out run --jobs 1 \
  --set "cases.0.path=$DIR/rectified" --set "cases.1.path=$DIR/rectified-true" \
  --set "matchers=[sad, ssd]" --set evaluation.calibration_spread.samples=4 \
  --set outputs.plots=false

grep -q "± calib" run/table1.md || { echo "FAIL: no ± calib column"; cat run/table1.md; exit 1; }
# calibration.csv: one row per matcher of the calibrated case, a positive spread.
awk -F, 'NR > 1 { n++; if ($1 != "calibrated" || !($6 > 0) || $4 != 4) bad = 1 }
         END { exit !(n == 2 && !bad) }' run/calibration.csv ||
  { echo "FAIL: calibration.csv"; cat run/calibration.csv; exit 1; }
# Table 1 from the calibrated rig within 2 points of the true rig's, per matcher.
awk -F, 'NR > 1 { m[$1 "," $3] = $4 }
         END { for (k in m) { split(k, p, ","); if (p[1] != "calibrated") continue;
                 d = m[k] - m["true-rig," p[2]]; if (d < -2 || d > 2) bad = 1; n++ }
               exit !(n == 2 && !bad) }' run/table1.csv ||
  { echo "FAIL: calibrated and true Table 1 differ"; cat run/table1.csv; exit 1; }
echo "tutorial chain ok"
cat run/table1.md
