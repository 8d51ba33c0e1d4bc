# The cost model's full-size bench (experiments/cost_model.cc): one frame each
# of the paper's fluorescent and noon-sunny daylight renders at 800x600 with
# every matcher, one job at a time. Its records, in results/bench/cost-800x600/,
# give scripts/fit-cost-model.py how matching time grows with resolution, which
# the 400x300 and Middlebury runs alone cannot.
# Run: thirdeye run configs/cost-bench.yaml --out out/cost-bench --no-report
thirdeye_experiment: 1
name: cost-bench
cases:
  - name: fluorescent
    render: render/fluorescent.yaml
    frames: 1
    set: [sequence.frame_interval_s=0.1]
  - name: daylight
    render: render/daylight.yaml
    frames: 1
    set: [lighting.time_of_day=noon, lighting.sun_elevation_deg=45, lighting.sun_azimuth_deg=250, lighting.weather=sunny]
matchers: all
evaluation:
  # prediction_error: thirdeye's default (census 5x5, search within 1 px, informative
  # pixels; docs/evaluation.md); any option of that page can be set here.
  variants:
    paper: {comparison: sad, color: luma, window: 3, tolerance: 10, search_radius: 0, informative: false}   # the study's eq. 1 as written
    gain_sad: {comparison: gain_sad, window: 3, tolerance: 8, search_radius: 0, informative: false}   # thirdeye's default before the census one
  maps: filled         # N(t) and ground truth both on the hole-filled map
runner: {jobs: 1, threads_per_job: 1, time_limit_s: 1200}
outputs: {disparities: false, example_frames: 0, plots: false}
