# The README's default job: the study's three lighting cases rendered small
# (400x300, 5 frames each), every registered matcher, scored by the prediction
# error and against the renderer's exact ground truth. About 5-10 minutes on
# two cores. Run: thirdeye run configs/quick.yaml --out out/quick
# Keys are documented in docs/experiments.md.
thirdeye_experiment: 1
name: quick
description: >-
  The three lighting cases of the study (fluorescent with a magnetic ballast and
  unsynchronised shutters, incandescent, daylight), rendered small with exact ground
  truth; every matcher; m_N and sigma^2 of N(t) and the validation of N(t) against
  ground truth.
seed: 1
cases:
  - name: fluorescent
    render: render/fluorescent-small.yaml
    frames: 5
  - name: incandescent
    render: render/incandescent-small.yaml
    frames: 5
  - name: daylight
    render: render/daylight-small.yaml
    frames: 5
matchers: all
evaluation:
  # prediction_error: thirdeye's default (census 5x5, search within 1 px, informative
  # pixels; docs/evaluation.md); any option of that page can be set here.
  variants:
    paper: {comparison: sad, color: luma, window: 3, tolerance: 10, search_radius: 0, informative: false}   # the study's eq. 1 as written
    gain_sad: {comparison: gain_sad, window: 3, tolerance: 8, search_radius: 0, informative: false}   # thirdeye's default before the census one
  maps: filled         # N(t) and ground truth both on the hole-filled map
runner:
  jobs: 0              # one job per core
  threads_per_job: 1
  time_limit_s: 600
outputs:
  disparities: true
  example_frames: 1
  plots: true
