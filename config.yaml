# skyline configuration. Every parameter has the thesis value as its default; the
# comment cites the thesis section. Validated against config.schema.yaml before any
# job runs: an unknown key, a wrong type or an out-of-range value stops the run with
# a message naming the key.

seed: 0                 # master seed: same config + seed -> identical outputs
on_bad_input: error     # error: stop naming the file | skip: skip it and list it in the report

# Data sets (thesis 4.1). kind: synthetic (rendered, skyline/synth), thesis-gt (photo +
# copy with the skyline drawn in red), sky-mask (0 = sky), csv (per-column rows),
# geopose3k (folders with info.txt). optional: true skips a set whose path is absent.
# split: mode all_test | all_train | random (n_train or fraction, seeded) | list (train_ids).
datasets:
  - name: basalt        # Basalt Hills role: 45 homogeneous images, 9 for training (4.1)
    kind: synthetic
    preset: basalt
    n_images: 45
    split: {mode: random, n_train: 9}
  - name: web           # Web role: 80 diverse scenes, all test (4.1)
    kind: synthetic
    preset: web
    n_images: 80
    split: {mode: all_test}
  - name: alps          # CH1 role: 203 Alpine scenes; a training split for chapter 6
    kind: synthetic
    preset: alps
    n_images: 203
    split: {mode: random, fraction: 0.3}
  - name: nohorizon     # images without a skyline (5.1)
    kind: synthetic
    preset: nohorizon
    n_images: 40
    split: {mode: all_test}
  - name: partial       # partial horizons (5.2: the thesis finds 35 of 40)
    kind: synthetic
    preset: partial
    n_images: 40
    split: {mode: all_test}
  - name: geoloc        # geo-localization photos from real SRTM terrain (7.2)
    kind: synthetic
    preset: geoloc
    n_images: 50
    split: {mode: all_test}
  - name: web-dev10     # 10 real photos of the thesis's Web set (development only)
    kind: thesis-gt
    path: ../shared/data/web-dev10
    optional: true
    split: {mode: all_test}
  - name: alps5         # 5 real Alpine photos with sky masks (development only)
    kind: sky-mask
    path: ../shared/data/alps5
    optional: true
    split: {mode: all_test}

# Stage sections follow. Each belongs to one stage (rules/<stage>.smk).

# section: synth
synth: {}

# section: edges
# section: sampling
# section: features
# section: dp
# section: lie
# section: costs
# section: edge_svm

# section: patches
# section: svm
# section: cnn
# section: dcsi
# section: fusion
# section: detect

# section: verify

# section: segment

# section: geoloc

report:
  title: "skyline: reproduction of Ahmad, Machine Learning based Mountainous Skyline Detection and Visual Geo-Localization"
  examples: 4           # example images per figure grid
