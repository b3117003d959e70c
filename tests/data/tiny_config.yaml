# Overlay on config.yaml for the workflow test: tiny synthetic data sets, small images.
seed: 7
datasets:
  - {name: basalt, kind: synthetic, preset: basalt, n_images: 6, split: {mode: random, n_train: 3}}
  - {name: web, kind: synthetic, preset: web, n_images: 4, split: {mode: all_test}}
  - {name: alps, kind: synthetic, preset: alps, n_images: 6, split: {mode: random, n_train: 3}}
  - {name: nohorizon, kind: synthetic, preset: nohorizon, n_images: 3, split: {mode: all_test}}
  - {name: partial, kind: synthetic, preset: partial, n_images: 3, split: {mode: all_test}}
  - {name: geoloc, kind: synthetic, preset: geoloc, n_images: 3, split: {mode: all_test}}
synth:
  height: 120
  width: 320
report:
  title: skyline tiny
