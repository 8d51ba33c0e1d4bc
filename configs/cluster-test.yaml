# The small experiment of scripts/cluster-test.sh: real Tsukuba (three view
# selections) and three frames of the small fluorescent render (4 samples per
# pixel), five cheap matchers, 30 jobs. 6 frames, so each of 3 shards owns one
# of each case; `fbs` (about 0.5 s a job) comes last in every frame, so a shard
# that has written its first record still has seconds of work left.
# Run: thirdeye run configs/cluster-test.yaml --out out/cluster-test
thirdeye_experiment: 1
name: cluster-test
description: >-
  Scale-out check: Tsukuba and a small rendered fluorescent case, five matchers; a
  sharded run must give the same tables as one process.
seed: 1
data_root: ../../shared/data      # overridden by --data or $THIRDEYE_DATA
cases:
  - name: tsukuba
    lighting: laboratory
    source: tsukuba
    data: middlebury/2001/tsukuba
    views:
      - {ref: 3, right: 4, third: 5}
      - {ref: 3, right: 4, third: 2}
      - {ref: 3, right: 5, third: 4}
  - name: fluorescent
    render: render/fluorescent-small.yaml
    frames: 3
    set: [quality.samples_per_pixel=4]
matchers: [sad, shd, elas, bp, fbs]
evaluation:
  # The cheap single-pass comparison: this config tests scale-out, not the metric,
  # and the census search would double the test's time.
  prediction_error: {comparison: gain_sad, window: 3, tolerance: 8, search_radius: 0, informative: false}
  variants:
    paper: {comparison: sad, color: luma, window: 3, tolerance: 10, search_radius: 0, informative: false}   # the study's eq. 1 as written
  maps: filled         # N(t) and ground truth both on the hole-filled map
runner:
  jobs: 0
  threads_per_job: 1
  time_limit_s: 300
outputs:
  disparities: false
  example_frames: 0
  plots: false
