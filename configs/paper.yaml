# The study's design at full size: 100 fluorescent frames (magnetic ballast,
# unsynchronised shutters), 60 daylight frames (morning, noon and evening;
# sunny and cloudy) and 60 incandescent frames, 800x600, all 14 matchers.
# 3080 jobs: for a long run or a cluster. Shard it, e.g. with GNU parallel:
#   parallel thirdeye run configs/paper.yaml --out out/paper --shard {}/8 --no-report ::: $(seq 8)
#   thirdeye report out/paper
# or with Slurm: sbatch scripts/slurm-run.sh configs/paper.yaml out/paper 32
thirdeye_experiment: 1
name: paper
description: >-
  The study's three lighting cases at the study's size and frame counts (100 fluorescent,
  60 daylight, 60 incandescent frames at 800x600), rendered with exact ground truth; all
  14 matchers; Table 1, Fig. 4 and the validation of N(t) against ground truth.
seed: 1
cases:
  - name: fluorescent
    render: render/fluorescent.yaml
    frames: 100
    set: [sequence.frame_interval_s=0.1]    # 100 frames along the same 10 m of corridor
  - name: daylight
    lighting: daylight
    render: render/daylight.yaml
    # daylight.yaml names the sun position explicitly, so each part sets it (window side).
    parts:
      - {name: morning-sunny, frames: 10, set: [lighting.time_of_day=morning, lighting.sun_elevation_deg=18, lighting.sun_azimuth_deg=235, lighting.weather=sunny]}
      - {name: morning-cloudy, frames: 10, set: [lighting.time_of_day=morning, lighting.sun_elevation_deg=18, lighting.sun_azimuth_deg=235, lighting.weather=cloudy]}
      - {name: noon-sunny, frames: 10, set: [lighting.time_of_day=noon, lighting.sun_elevation_deg=45, lighting.sun_azimuth_deg=250, lighting.weather=sunny]}
      - {name: noon-cloudy, frames: 10, set: [lighting.time_of_day=noon, lighting.sun_elevation_deg=45, lighting.sun_azimuth_deg=250, lighting.weather=cloudy]}
      - {name: evening-sunny, frames: 10, set: [lighting.time_of_day=evening, lighting.sun_elevation_deg=10, lighting.sun_azimuth_deg=275, lighting.weather=sunny]}
      - {name: evening-cloudy, frames: 10, set: [lighting.time_of_day=evening, lighting.sun_elevation_deg=10, lighting.sun_azimuth_deg=275, lighting.weather=cloudy]}
  - name: incandescent
    render: render/incandescent.yaml
    frames: 60
    set: [sequence.frame_interval_s=0.15]
matchers: all
evaluation:
  # prediction_error: thirdeye's default (census 5x5, search within 1 px, informative
  # pixels; docs/evaluation.md); any option of that page can be set here.
  variants:
    paper: {comparison: sad, color: luma, window: 3, tolerance: 10, search_radius: 0, informative: false}   # the study's eq. 1 as written
    gain_sad: {comparison: gain_sad, window: 3, tolerance: 8, search_radius: 0, informative: false}   # thirdeye's default before the census one
  maps: filled         # N(t) and ground truth both on the hole-filled map
runner:
  jobs: 0
  threads_per_job: 1
  time_limit_s: 3600
  memory_limit_mb: 8000
outputs:
  disparities: false     # 3080 maps of 800x600 floats are 5.9 GB; keep the records only
  example_frames: 1
  plots: true
