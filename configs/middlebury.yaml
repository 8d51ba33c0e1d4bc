# Real triplets with ground truth from ../shared/data (Middlebury; see its README
# for credit): Tsukuba's five collinear views, and Books with the pair and the
# third view taken at different exposures and under different illumination,
# the real counterparts of the study's brightness differences.
# Run: thirdeye run configs/middlebury.yaml --out out/middlebury [--data DIR]
thirdeye_experiment: 1
name: middlebury
description: >-
  Real Middlebury triplets with ground truth: Tsukuba (pair col3/col4 or col3/col5,
  third view any other column) and Books (pair and third view at different exposures
  and illuminations). Every matcher; N(t) validated against the ground truth.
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
      - {ref: 3, right: 4, third: 1}
      - {ref: 3, right: 5, third: 4}
      - {ref: 3, right: 5, third: 2}
      - {ref: 3, right: 5, third: 1}
  - name: books-exposure
    lighting: exposure differences
    source: books2005
    data: middlebury/2005-third/books
    views:
      - {pair: exp0, third_dir: exp0, third_view: view3}   # same exposure: the reference case
      - {pair: exp0, third_dir: exp0, third_view: view4}
      - {pair: "", third_dir: exp0, third_view: view3}     # pair at the standard exposure
      - {pair: "", third_dir: exp0, third_view: view4}
      - {pair: exp2, third_dir: exp0, third_view: view3}   # pair at the long exposure
      - {pair: exp2, third_dir: exp0, third_view: view4}
  - name: books-illumination
    lighting: illumination change
    source: books2005
    data: middlebury/2005-third/books
    views:
      - {pair: exp0, third_dir: light3-exp0, third_view: view3}
      - {pair: exp0, third_dir: light3-exp0, third_view: view4}
      - {pair: "", third_dir: light3-exp0, third_view: view3}
      - {pair: "", third_dir: light3-exp0, third_view: view4}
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
  time_limit_s: 1200
outputs:
  disparities: true
  example_frames: 1
  plots: true
