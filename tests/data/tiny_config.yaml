# Overlay on config.yaml for the workflow test: tiny synthetic data sets, small images,
# short trainings. Every stage runs; only sizes and iteration counts shrink.
seed: 7
datasets:
  - {name: basalt, kind: synthetic, preset: basalt, n_images: 6, split: {mode: random, n_train: 3}}
  - {name: web, kind: synthetic, preset: web, n_images: 5, split: {mode: all_test}}
  - {name: alps, kind: synthetic, preset: alps, n_images: 6, split: {mode: random, n_train: 3}}
  - {name: nohorizon, kind: synthetic, preset: nohorizon, n_images: 3, split: {mode: all_test}}
  - {name: partial, kind: synthetic, preset: partial, n_images: 3, split: {mode: all_test}}
  - {name: geoloc, kind: synthetic, preset: geoloc, n_images: 2, split: {mode: all_test}}
synth:
  height: 96
  width: 256
  realism: {n_images: 2, gallery_per_dataset: 1}
# Tables 4.1 and 4.3-4.6 on one data set (web) instead of two: the same table code with one
# column, and four jobs fewer (the svm and cnn DCSIs, the fused and the edge paths of basalt)
edges: {table_datasets: [web]}
costs: {table_datasets: [web]}
dcsi: {table_datasets: [web]}
edge_svm:
  n_folds: 2
  eval_max_neg: 200
sampling: {n_pos: 60, n_neg: 60}
cnn: {epochs: 2, max_patches: 1000}
segment:
  methods: [dcsi, ale, fcn8s, segnet]
  ale: {n_rectangles: 20, samples_per_image: 200, n_trees: 5, max_depth: 8, work_width: 96}
  fcn: {epochs: 1, work_width: 128}
  segnet: {epochs: 1, input_size: [48, 64]}
  crossval: {datasets: [alps], methods: [dcsi, fcn8s], n_folds: 2, radius_m: 2000}
geoloc:
  # the thesis's fitness and ours (the reaches search); dcsi_contrast and the oracle band are
  # the same rule on other scores (the ablation still runs the oracle): one job each saved
  scores: [dcsi, dcsi_reaches]
  radius_m: 10000
  max_distance_m: 10000
  n_azimuths: 1800
  reaches: {max_distance_m: [5000], cap_px: 10.0, polish_deg: [0.5, 0.3, 0.5]}
  pso: {n_particles: 10, n_iterations: 10, restarts: 1}
report:
  title: skyline tiny
context:
  datasets: [alps, web]
  n_folds: 2
  failure_examples: 2
  weight_grid: [0.25, 0.5]
  patches: {epochs: 1, max_patches: 2000}
  train: {steps: 10, batch_size: 2, crop: [48, 96], work_width: 128, widths: [4, 8, 8, 8, 8]}
locate:
  # the position stage on the two synthetic geoloc photos over a coarse index of the committed
  # tile (the plumbing of index, locate_real and table_7_position, not its accuracy)
  dem_dir: data/dem
  datasets: [geoloc]
  skylines: [truth]
  index: {spacing_m: 5000.0, reach_m: 10000.0, n_azimuths: 360, eye_height_m: 1.7, refraction: 0.13}
  shortlist: 4
