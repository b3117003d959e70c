# skyline configuration. Each comment says what a parameter means, its unit, and where its
# default comes from: a thesis section ("3.5.3", "eq. 4.2"), or "ours" (not in the thesis)
# with the docs page that measured it. Where the thesis gives a value it is the default.
# Validated against config.schema.yaml before any job runs: an unknown key, a wrong type
# or an out-of-range value stops the run with a message naming the key. Units: px = image
# pixels (rows or columns), deg = degrees, m = metres, nats = natural-log likelihood units,
# share = a fraction in [0, 1].

seed: 0                 # master seed of every random draw: same config + seed -> identical outputs
on_bad_input: error     # a corrupt or unreadable input: error = stop naming the file | skip = skip
                        #   it and list it in the report (docs/own-data.md, "Bad input")

# Photo collections (ours; rules/collection.smk, not part of `all`; docs/collections.md):
#   snakemake --cores 2 detect_collection --config collection=DIR collection_shard=K
collection: null        # folder of photos, searched recursively (any image format); null = none
collection_shard: 200   # mean photos per shard (count), one job each; content-defined shards, so
                        #   adding photos reruns only the shards they join
collection_method: default  # skyline.detect method (default: the shipped default of skyline detect)
collection_examples: 12 # least confident photos on the summary's contact sheet (count)

# Data sets (thesis 4.1; layouts in docs/own-data.md). kind: synthetic (rendered,
# skyline/synth), thesis-gt (photo + copy with the skyline drawn in red), sky-mask (0 = sky),
# ch1 (the native CH1 layout), csv (per-column rows), geopose3k (folders with info.txt).
# optional: true skips a set whose path is absent. n_images: scenes rendered (count).
# split: mode all_test | all_train | random (n_train images or a fraction, seeded) | list (train_ids).
# The real sets read the optional development data folder ../shared/data (never committed).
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
  - name: ch1-dev       # 98 real CH1 photos (Baatz et al. 2012; thesis 4.1): sky masks, GPS,
    kind: ch1           #   focal length. For the full CH1 download, point path at its folder
                        #   (docs/context-detector.md, "Targets")
    path: ../shared/data/ch1-dev
    optional: true
    split: {mode: all_test}   # real-data figures come from grouped cross-validation
    source: CH1 (Baatz et al., ECCV 2012)
    license: "CC BY-SA, Computer Vision and Geometry Group, ETH Zurich"

# Stage sections follow. Each belongs to one stage (rules/<stage>.smk).

# section: synth
# Synthetic scenes (ours, skyline/synth): the embedded default data. Each preset plays the
# role of one thesis data set (4.1, 5.1, 5.2, 7.2.1) at the thesis resolution 519x1388 (4.1).
# Values [lo, hi] are drawn uniformly per scene; biomes / skies are categorical weights; keys
# left out take skyline.synth.DEFAULTS; every key, its unit and meaning are documented in the
# docstring of skyline/synth/dataset.py (heights and distances in m, angles in deg, treeline /
# snowline as shares of the terrain's elevation range, skyline_at as a share of the image
# height). The preset values are ours, chosen to look like the thesis's data sets.
synth:
  height: 519           # image height, px (thesis 4.1: all images 519x1388)
  width: 1388           # image width, px (4.1)
  realism:              # realism report, ours (rules/synth.smk, skyline.experiments.realism)
    n_images: 12        # images measured per data set (count)
    band_px: 12         # height of the sky / ground bands beside the skyline, px
    gallery_per_dataset: 3  # images per data set in the gallery figure (count)
  presets:
    basalt:             # Basalt Hills role (4.1): one homogeneous arid hill region seen
      name: basalt      # from a ground robot; the thesis trains on 9 of its 45 images
      kind: normal
      terrain: {source: procedural, size: 1024, spacing_m: 30.0, relief_m: [250.0, 500.0],
                base_m: 1300.0, ridged: 0.4, roughness: 0.6, warp: 0.12, terraces: 0,
                feature_m: 3000.0,
                images_per_terrain: 1000}   # one region: every image on the same terrain
      camera: {height_m: [0.8, 1.6], fov_deg: [55.0, 62.0], roll_sigma_deg: 1.0,
               skyline_at: [0.25, 0.5], viewpoint: [0.2, 0.8], openness: 0.3}
      biomes: {arid: 1}
      skies: {clear: 3, pale: 2, hazy: 1}
      treeline: [0.0, 0.15]
      snowline: 5.0                  # no snow in the arid hills
      rock_slope: [12.0, 20.0]       # dark basalt outcrops on moderate slopes
      forest_density: [0.2, 0.4]
      tree_height_m: [1.5, 3.0]      # sage brush and junipers, no forest
      dryness: [0.5, 0.9]
      weather: {cloud_prob: 0.4, cloud_cover: [0.05, 0.35], cirrus_prob: 0.3,
                ridge_cloud_prob: 0.0, fog_prob: 0.0, visibility_km: [60.0, 150.0],
                sun_el_deg: [20.0, 65.0]}
      camera_fx: {strength: 0.5}
    web:                # Web role (4.1): 80 diverse web photos, palettes and weather
      name: web
      kind: normal
      terrain: {source: procedural, size: 1024, spacing_m: 40.0, relief_m: [300.0, 2500.0],
                base_m: [200.0, 1200.0], ridged: [0.0, 0.9], roughness: [0.2, 0.8],
                warp: [0.05, 0.25], terraces: 0, images_per_terrain: 8}
      camera: {height_m: [1.6, 40.0], fov_deg: [40.0, 75.0], roll_sigma_deg: 1.5,
               skyline_at: [0.15, 0.55], viewpoint: [0.4, 0.95]}
      biomes: {alpine: 1, meadow: 1.5, arid: 1, autumn: 0.7, desert: 0.7}
      skies: {clear: 3, deep: 1, pale: 2, hazy: 1, sunset: 0.6, overcast: 0.6}
      treeline: [0.3, 1.0]
      forest_density: [0.4, 1.0]
      weather: {cloud_prob: 0.6, cloud_cover: [0.1, 0.6], cirrus_prob: 0.3,
                ridge_cloud_prob: 0.15, fog_prob: 0.1, visibility_km: [20.0, 150.0],
                sun_el_deg: [8.0, 60.0]}
      camera_fx: {strength: 1.0}
    alps:               # CH1 role (4.6, 6): snowy, layered, cloudy Alpine scenes
      name: alps
      kind: normal
      terrain: {source: procedural, size: 1024, spacing_m: 45.0, relief_m: [2000.0, 3200.0],
                base_m: [500.0, 900.0], ridged: [0.6, 0.95], roughness: [0.4, 0.8],
                warp: [0.1, 0.25], terraces: 0, images_per_terrain: 8}
      camera: {height_m: [1.6, 30.0], fov_deg: [40.0, 70.0], roll_sigma_deg: 1.5,
               skyline_at: [0.15, 0.5], viewpoint: [0.35, 0.8]}
      biomes: {alpine: 3, meadow: 1}
      skies: {deep: 3, clear: 3, pale: 1, hazy: 0.5, overcast: 0.5}
      treeline: [0.3, 0.5]
      snowline: [0.3, 0.7]
      snow_slope: [45.0, 62.0]
      forest_density: [0.6, 1.0]
      tree_height_m: [10.0, 25.0]
      dryness: [0.0, 0.3]
      weather: {cloud_prob: 0.7, cloud_cover: [0.1, 0.7], cirrus_prob: 0.3,
                ridge_cloud_prob: 0.35, fog_prob: 0.3, visibility_km: [40.0, 200.0],
                sun_el_deg: [15.0, 60.0]}
      camera_fx: {strength: 0.9}
    nohorizon:          # 5.1: no skyline in view (camera looking down into terrain, or fog)
      name: nohorizon
      kind: nohorizon
      terrain: {source: procedural, size: 1024, spacing_m: 40.0, relief_m: [600.0, 2500.0],
                base_m: [300.0, 900.0], ridged: [0.2, 0.9], roughness: [0.3, 0.7],
                warp: [0.05, 0.2], terraces: 0, images_per_terrain: 8}
      camera: {height_m: [1.6, 60.0], fov_deg: [40.0, 70.0], roll_sigma_deg: 2.0,
               viewpoint: [0.5, 0.95], nohorizon_margin_deg: [1.0, 15.0]}
      camera_fx: {strength: 0.9}
    partial:            # 5.2: the skyline spans only part of the width (a near slope
      name: partial     # rises above the top edge on one side; the thesis finds 35 of 40)
      kind: partial
      terrain: {source: procedural, size: 1024, spacing_m: 40.0, relief_m: [600.0, 2500.0],
                base_m: [300.0, 900.0], ridged: [0.2, 0.9], roughness: [0.3, 0.7],
                warp: [0.05, 0.2], terraces: 0, images_per_terrain: 8}
      camera: {height_m: [1.6, 20.0], fov_deg: [45.0, 70.0], roll_sigma_deg: 1.5,
               skyline_at: [0.2, 0.5], viewpoint: [0.3, 0.8], partial_fraction: [0.15, 0.7]}
      camera_fx: {strength: 0.9}
    geoloc:             # 7.2.1: photos from real SRTM terrain at known positions; the prior
      name: geoloc      # orientation is the truth plus phone-sensor noise
      kind: geoloc
      terrain: {source: dem, path: data/dem/N36E137.hgt, radius_m: 40000.0,
                lat_range: [36.2, 36.8], lon_range: [137.25, 137.75]}
      camera: {height_m: 1.7, fov_deg: [45.0, 65.0], roll_sigma_deg: 1.5,
               skyline_at: [0.2, 0.5], pitch_limit_deg: 15.0}
      prior_sigma_deg: {yaw: 5.0, pitch: 2.0, roll: 2.0}
      biomes: {japan: 1}
      skies: {clear: 2, deep: 1, pale: 2, hazy: 1, overcast: 0.3}
      treeline_m: [2300.0, 2600.0]   # Northern Japanese Alps: forest to ~2500 m
      snowline_m: [2600.0, 4500.0]   # seasonal: from spring snow to snow-free summer
      snow_slope: [35.0, 50.0]
      rock_slope: [36.0, 44.0]       # steep but forested: rock only on the steepest faces
      forest_density: [0.6, 1.0]
      tree_height_m: [8.0, 20.0]
      dryness: [0.0, 0.3]
      weather: {cloud_prob: 0.6, cloud_cover: [0.1, 0.5], cirrus_prob: 0.3,
                ridge_cloud_prob: 0.1, fog_prob: 0.2, visibility_km: [40.0, 150.0],
                sun_el_deg: [15.0, 60.0]}
      render: {max_distance_m: 40000.0, refraction: 0.13}
      camera_fx: {strength: 0.8}

# section: edges
edges:                  # Canny with MATLAB semantics and MSEE (thesis 3.1.1, 4.2.1)
  sigma: 2.0            # Gaussian sigma of the MSEE sweep's Canny, px (3.1.1: "sigma = 2 ... optimal")
  high_min: 0.05        # Canny high threshold swept from high_min to high_max in steps of high_step,
  high_max: 0.95        #   as a share of the largest gradient magnitude (3.1.1: 0.05 .. 0.95,
  high_step: 0.05       #   19 maps)
  low_ratio: 0.4        # low threshold as a share of the high one (3.1.1: 0.4 x high)
  k: 3                  # MSEE: a pixel is an edge in more than k of the maps (count; eq. 3.1, k = 3)
  msee_variant: thesis  # thesis: sum > k (eq. 3.1) | consecutive: k consecutive maps (3.1.1 text)
  baseline_sigma: 1.4142135623730951  # "plain Canny" of Table 4.1, px: MATLAB edge(I, 'canny')
  baseline_percent_not_edges: 0.7     #   defaults (sigma sqrt 2; automatic thresholds leaving
                                      #   this share of pixels below the high threshold)
  table_datasets: [basalt, web, web-dev10]   # Table 4.1 rows (absent sets are skipped)
  figure_dataset: basalt                     # Figures 3.1, 3.3, 3.6
# section: sampling
sampling:               # training key points (3.1.2, 4.1)
  n_pos: 343            # positives per training image (count), uniform along the truth (4.1)
  n_neg: 343            # negatives per image (count), random non-horizon MSEE edges (4.1)
  margin: 5             # negatives lie more than this many rows from the truth, px (6.2.1)
# section: features
features:               # descriptors on 16x16 windows (3.1.3), vlfeat definitions
  descriptors: [sift, lbp, hog, sift-lbp, sift-hog, lbp-hog, sift-lbp-hog]  # Table 4.2 rows
# section: dp
dp:                     # multi-stage graph of the edge-based method (2.1.1, 3.3.1)
  delta: 1              # rows a path may move between neighbouring columns, px (3.5.3: delta = 1)
  link_weight: 1.0      # cost per row moved, |i - k| (eq. 2.3)
  intra_stage: false    # links within a column (4.4.2's variant; the thesis runs without)
# section: lie
lie:                    # Lie et al. [3] baseline (2.1.1)
  delta: 1              # rows a path may move per column, px; as in Figure 2.1 (no other value given)
  tog: 4                # tolerance of gap: columns a path may bridge without edges, px (Figure 2.1)
  edge_cost: 1.0        # low cost l of an edge node (eq. 2.2)
  dummy_cost: 10.0      # "high cost" of a gap-filling dummy node (2.1.1 gives no value; ours)
  fallback_cost: 1000000.0  # non-edge cost when no finite path exists (eq. 2.2 has infinity; ours)
  canny_sigma: 1.4142135623730951   # edge map, px: MATLAB edge(I, 'canny') defaults (sigma sqrt 2,
  canny_percent_not_edges: 0.7      #   this share of pixels below the automatic high threshold)
# section: costs
costs:                  # nodal costs of the edge-based method (3.3), Table 4.3
  w1: 0.5               # weight of G_r's two terms, share (eq. 3.8, w1 = 0.5)
  w2: 0.5               # weight of the scores against G_r, share (eq. 3.11, w2 = 0.5)
  gradient_sigma: 2.0   # Gaussian smoothing of the gradient Gamma, px (eq. 3.6; ours: as the MSEE Canny)
  tog: 4                # gap filling on the classified edges, columns (3.2.2; as Lie et al.)
  edge_cost: 1.0        # l on E_+ (eq. 3.4)
  dummy_cost: 10.0      # cost of a gap-filling dummy node (as Lie et al.; ours)
  table_datasets: [basalt, web, web-dev10]   # Table 4.3 columns (basalt: test split)
  failure_examples: 4   # Lie et al. failures shown (Figures 4.3 / 4.5; count)
# section: edge_svm
edge_svm:               # edge classifiers (3.1.3, 4.2.2)
  train_dataset: basalt # the 9 Basalt Hills training images (4.1)
  descriptor: sift-hog  # the chosen classifier (4.2.2: SIFT-HOG)
  C: 1.0                # soft-margin constant of the linear SVM on standardized features
                        #   (MATLAB svmtrain defaults, which the thesis used)
  max_iter: 20000       # solver iterations (ours: enough to converge on every fold)
  cv_dataset: basalt    # 5-fold CV: 9 train / 36 test images per fold (4.2.2)
  n_folds: 5            # folds of Table 4.2's cross-validation (4.2.2)
  eval_tolerance: 2     # an MSEE pixel within this many rows of the truth is a horizon edge, px (ours)
  eval_max_neg: 1500    # non-horizon MSEE pixels evaluated per test image (random subset; ours)

# section: patches
patches:                # 16x16 intensity patches of the edge-less classifiers (3.4.1)
  normalization: global # "normalize pixel intensities between -1 and 1" (3.4.1): 2 g - 1;
                        # variants minmax / zscore are per patch (SVM only)
# section: svm
svm:
  C: 1.0                # linear SVM (3.4.1: "a linear kernel"); soft-margin constant
# section: cnn
cnn:                    # C(4@5x5)-S(2x2)-C(8@3x3)-S(2x2) of 3.4.1; training is ours
  activation: sigmoid   # as in the CNN toolbox the thesis cites [27]
  epochs: 40            # passes over the training patches (ours)
  batch_size: 64        # patches per step (ours)
  lr: 0.01              # Adam learning rate (ours)
  weight_decay: 0.0     # L2 weight decay (ours)
  max_patches: 10000    # ours, CPU budget: larger training sets are subsampled (seeded; count)
# section: dcsi
dcsi:
  train_dataset: basalt # "only 9 images for training" of Basalt Hills (3.4.1, 4.1)
  score_norm:           # scores "normalized in the interval [0, 1]" (3.5.1; how is not said; ours,
                        #   docs/results.md, "Where the thesis is silent"):
    svm: sigmoid        # Platt-scaled decision values
    cnn: minmax         # logits rescaled per image (the CNN's probabilities saturate)
  m: 75                 # mDCSI keeps the m highest scores per column (count; 3.5.2: 50-100)
  c: 0.0                # "a very low score c" for the other pixels (eq. 3.13)
  delta: 1              # nodes i-1, i, i+1 of the next stage, px (3.5.3)
  link_weight: 0.0      # 3.5.3 text: links "with zero costs"; eq. 3.15 writes |i-k| (= 1.0)
  table_datasets: [basalt, web, web-dev10, alps5]   # columns of Tables 4.4-4.6 (when present)
  figure_datasets: [web, web-dev10]                 # Figures 3.9 / 4.2
  figure_images: 3      # example images per figure (count)
  table_4_4:            # row label -> method (results/paths/{dataset}/{method}.parquet)
    Lie et al. [3]: lie
    G_r: gr
    SVM-mDCSI: svm-mdcsi
    CNN-mDCSI: cnn-mdcsi
    SVM-DCSI: svm-dcsi
    CNN-DCSI: cnn-dcsi
  table_4_5:
    SIFT+HOG Edges: cls_edges
    SIFT+HOG Scores: cls_scores
    SIFT+HOG Scores + G_r: cls_scores_gr
    SVM-mDCSI: svm-mdcsi
    CNN-mDCSI: cnn-mdcsi
# section: fusion
fusion:                 # fusion of DCSI and edges / gradients (4.5.5)
  classifiers: [svm]    # SVM-DCSI + ... (Table 4.6); add cnn for the CNN variants
  kinds: [canny, msee, gr]
  map: dcsi             # fuse the full DCSI (Table 4.6); mdcsi: eq. 3.13 first
  boost: 0.5            # b of eqs. 4.2 / 4.3, the score boost on edge pixels: no value in the
                        #   thesis; ours, chosen on web-dev10 (docs/results.md, "Where the thesis is silent")
  w2: 0.5               # eq. 3.11 weight of the score against G_r (3.3.4)
  canny: {}             # keyword arguments of skyline.edges.msee.canny (MATLAB defaults, sigma 2)
  msee: {}              # keyword arguments of skyline.edges.msee.msee (eq. 3.1 defaults)
  gr: {}                # keyword arguments of skyline.edges.costs G_r (eq. 3.8, w1 = 0.5)
  alps_dataset: [ch1-dev, alps]  # Figure 4.12: error distribution on CH1 (4.5.6): the real
                        #   CH1 photos when present, else the synthetic CH1-role set
  figure_dataset: web   # Figure 4.11
  table_4_6:
    SIFT+HOG Edges: cls_edges
    SVM-mDCSI: svm-mdcsi
    SVM-DCSI+G_r: svm-dcsi+gr
    SVM-DCSI+MSEE Edges: svm-dcsi+msee
    SVM-DCSI+Canny Edges: svm-dcsi+canny
# section: detect
detect:                 # the shipped model of `skyline detect` (rule export_model)
  train_sets: [basalt, basalt+alps]  # candidate training data ("+" joins training splits)
  methods: [svm-dcsi, svm-mdcsi, cnn-dcsi, cnn-mdcsi, svm-dcsi+canny, svm-dcsi+msee,
            cnn-dcsi+canny, cnn-dcsi+msee]
  select_on: [web-dev10, alps5]      # real photos decide (mean error over their images)
  fallback_select: web               # when no real photos are present
  # shipped verifiers (rule detect_verifiers; 4.5.7 / 5.1): one per method of `methods`,
  # trained on the selected model's paths: good / faulty (eq. 4.1 error <= verify.good_error_px)
  # on the images of verifier_splits of verifier_datasets, no_horizon on verify.nohorizon_dataset
  verifier_datasets: [web, basalt]   # web: not in any training set; basalt: its test split
  verifier_splits: [test]            # never the images the shipped model was trained on
  partial: true                      # visible extent (5.2) before the DP, as skyline.detect does

# section: context
context:                # context-aware detector (ours, beyond the thesis; skyline.context,
                        # rules/context.smk): a small sky network on the downscaled photo adds a
                        # band cost to the DP and gives the verdict and the extent. Every default
                        # below is ours, measured by grouped cross-validation on the real photos:
                        # docs/context-detector.md; the variants left out: docs/experiments.md
  datasets: [ch1-dev, web-dev10, alps5]  # real photos it is trained and cross-validated on
  radius_m: 2000        # photos within this distance share a camera place, so one fold, m
  n_folds: 5            # folds of whole places of the grouped cross-validation (count)
  method: ctx+cnn-dcsi+msee   # ctx+ and the base cost: the thesis's CNN-DCSI + MSEE fusion (4.5.5)
  weight: 0.05          # weight of the band cost against the base cost (per column, the band
                        #   cost being in [0, 1]): chosen by nested grouped CV over weight_grid
                        #   (results/tables/table_context_weight.parquet; docs/context-detector.md,
                        #   "The band weight")
  weight_grid: [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5]  # band weights of the nested CV (rule context_crossval)
  tau: 8.0              # split cost above margin at which the band cost reaches 1, nats (summed over
                        #   the network's pixels of a column)
  margin: 8.0           # split cost above a column's best split that costs nothing, nats (the DCSI
                        #   and edges place the skyline inside); tau / margin first chosen on the
                        #   largest fold (docs/experiments.md, "The band weight over time")
  flip: true            # average the network's map with that of the mirrored photo (+12 ms a photo)
  threshold: 0.5        # confidence from which the verdict is `horizon`
  agreement_floor: 0.85 # share of the photo where path and network agree that maps to confidence 0
                        #   (full agreement: 1)
  no_horizon_share: 0.9 # no_horizon only when this share of the columns holds no skyline: a column
  confident: 0.9        #   holds one when 3 % of its pixels are confident sky (p >= confident) and
                        #   3 % confident ground (p <= 1 - confident); a probability. null: the 0.5
                        #   level (docs/context-detector.md, "The method")
  min_run: 0.05         # the extent is cut only at side runs of skyline-less columns of at least this
                        #   share of the width
  edge_cost: 0.5        # a thin sky the network is unsure of keeps its horizon, and a side run its
                        #   extent, where the path's mean nodal cost is at most this (a clear ridge;
                        #   negative: never; docs/context-detector.md, "Thin skies")
  evidence_nats: 128   # the DCSI and MSEE are computed only within this many nats of the network's
                        #   best split (skyline.context.evidence_region; null: the whole photo)
  basin_nats: 8         # ... and within this many nats of the split cost's other local minima (the
                        #   network's second split, which a low band weight lets the path take); null:
                        #   no basins
  intra_stage: true     # the DP may also walk up or down inside a column (thesis 4.4.2's variant), so
                        #   a cliff steeper than one row per column is followed, not cut across
  baseline: default     # the shipped thesis method the context method must beat to become the default
  failure_examples: 6   # photos in the gallery of the worst real failures (count)
  patches:              # the DCSI's patch CNN (3.4.1) of the ctx method, trained on the key points
                        #   (config sampling: 343 + 343 a photo, negatives on the MSEE edges) of
                        #   the real photos, one per fold (rule context_fold_cnn); other settings
                        #   as config cnn. The thesis's CNN is trained on rendered scenes
    epochs: 40          # passes over the key points, as config cnn
    max_patches: 0      # patches per training (count); 0 = every key point (about 66 000 a fold)
    clahe_clip: 2.0     # its patches are cut from the grey after CLAHE (8x8 tiles; OpenCV's clip
                        #   limit), in training and in detect: a faint far ridge gets the contrast of
                        #   a near one; null: the plain grey
  train:                # SkyContextNet training (ours; from scratch on the CPU)
    work_width: 384     # photos are classified at this width, px (aspect kept)
    widths: [16, 24, 32, 48, 64]  # channels of the encoder's stages (count)
    crop: [192, 288]    # training crops (height, width), px: the same share of the photo at 384 as
                        #   128x192 at 256
    pure_share: 0.2     # share of crops without a horizon (all sky / all ground bands)
    cloud_share: 0.5    # share of crops with clouds painted into their sky (skyline.context.paint_clouds)
    haze_share: 0.3     # share of crops with haze over the ground below the skyline (paint_haze)
    scale_range: [0.8, 1.25]  # random zoom of the training crops (scale factor)
    batch_size: 12      # crops per step (count)
    steps: 4000         # training steps (count)
    learning_rate: 0.004  # Adam learning rate
    weight_decay: 0.0001  # L2 weight decay
    precision: float32  # float32 | bfloat16 (the forward pass under CPU autocast, 1.6-1.8x faster
                        #   on AMX CPUs; measured worse: docs/experiments.md)

# section: verify
verify:                 # verification, no-horizon and partial horizons (thesis 4.5.7, 5)
  train_dataset: web    # Gaussian classifiers trained on the Web set's paths (4.5.7)
  test_dataset: [ch1-dev, alps]  # ... and tested on CH1 (the real photos when present, else the
                        #   synthetic Switzerland role): Table 4.7
  method: svm-dcsi+canny  # the fusion paths verified in 4.5.7 ("cost follows from eq. 4.2")
  good_error_px: 5.0    # good solution: eq. 4.1 error <= this, faulty above, px (4.5.7: 5 px)
  priors: equal         # class priors (none in the thesis): equal (MATLAB classify's default) | empirical
  covariance: full      # per-class covariances (quadratic) | pooled (one shared); not in the thesis
  threshold: 0.5        # confidence (a probability) from which the verdict is `horizon` (Bayes decision)
  nohorizon_dataset: nohorizon   # 5.1: images without a horizon, all should be rejected
  nohorizon_method: svm-mdcsi    # 5.1: "DCSIs ... based on the original edge-less approach"
  nohorizon_reference: alps      # true-horizon images whose wrong rejections are counted
  partial_dataset: partial       # 5.2 (the thesis finds 35 of 40)
  partial_model: svm    # the classifier whose mDCSI gives the extent (5.2: edge-less)
  window: 3             # averaging window of the mDCSI column means, columns (5.2: 1x3)
  rel_level: 0.5        # ours (no value in 5.2): a local maximum counts from lo + 0.5 (hi - lo)
  min_contrast: 0.25    # ours: a profile with (hi - lo) / hi below it spans the full width
  snap: peak            # 5.2: end points at the local maxima | level (ours: walk out to the level)
  found_min_overlap: 0.5  # ours: found = extent IoU >= 0.5 and error <= good_error_px on it
  detect_methods: [svm-dcsi+canny, svm-mdcsi]  # 3-class verifiers (good / faulty / no_horizon) for `skyline detect`
  figure_images: 3      # example rows of Figures 5.1 - 5.4 (count)

# section: segment
segment:                # sky segmentation: DCSI against FCN, SegNet and ALE (thesis 6)
  train_dataset: alps   # CH1 role: every method trains on its training split (6.3.1)
  test_datasets: [alps, alps5, web-dev10]  # test splits of these, when present (6.3.1)
  methods: [dcsi, ale, fcn8s, fcn32s, segnet]  # Table 6.1 rows we can train (also: fcn16s)
  crossval:                   # Tables 6.1 - 6.3 on real photos, trained on them (6.2: CH1)
    datasets: [ch1-dev]       # real sets with sky masks (absent sets are skipped)
    methods: [dcsi, ale, fcn8s, fcn32s, segnet]
    n_folds: 5                # folds of whole camera places (count; ours, as context.n_folds)
    radius_m: 2000            # photos within this distance share a place, m (ours)
  postprocessing:
    min_object_ratio: 0.5     # non-sky objects below 50% of the largest become sky (6.3.5)
    hole_connectivity: 4      # holes: sky not 4-connected to the border (MATLAB imfill)
    object_connectivity: 8    # non-sky objects: 8-connected (MATLAB bwconncomp)
  dcsi:                       # edge-less method, trained on the training split (6.2.1)
    n_pos: 343                # horizon key points per image (4.1)
    n_neg: 343                # non-horizon key points per image, on edges (6.2.1)
    C: 1.0                    # linear SVM (3.4.1)
    normalization: global     # 16x16 patches in [-1, 1] (3.4.1)
    score_norm: minmax        # DCSI scores in [0, 1] (3.5.1)
    delta: 1                  # DP neighbourhood (3.5.3)
    link_weight: 0.0          # as the dcsi stage: 3.5.3 "zero costs" (eq. 3.15: 1.0)
  ale:                        # ALE-style after Saurer et al. (6.1.1, 6.2.2)
    work_width: 200           # ours: images are classified at this width, px
    n_rectangles: 200         # random context rectangles (6.2.2: 200)
    rect_max_frac: 0.25       # ours: largest rectangle size / offset, share of the image
    samples_per_image: 1000   # ours: training pixels per image (half sky, half ground; count)
    n_trees: 50               # ours: extremely randomized trees of the pixel classifier (count)
    max_depth: 16             # ours: depth of each tree
    delta: 10                 # ours: DP neighbourhood, working-resolution rows
    link_weight: 0.5          # ours: smoothness cost per row of jump
    grad_weight: 5.0          # ours: reward for a gradient orthogonal to the skyline
  fcn:                        # FCN-8s/16s/32s-style, from scratch (6.1.2; no pretrained weights)
    widths: [16, 32, 48, 64, 96]  # ours: VGG16 has 64, 128, 256, 512, 512
    head: 128                 # ours: conv6/conv7 channels (VGG16: 4096)
    dropout: 0.5              # dropout after conv6 / conv7 (6.1.2: 50%)
    work_width: 256           # ours: images resized to this width, px, aspect kept (any size)
    epochs: 20                # ours: CPU budget (the thesis fine-tuned in Caffe)
    batch_size: 8             # ours: images per step
    learning_rate: 0.002      # ours: Adam learning rate
    weight_decay: 0.0001      # ours: L2 weight decay
    val_fraction: 0.15        # ours: share of the training images held out for validation
  segnet:                     # SegNet-style encoder-decoder, from scratch (6.1.3)
    widths: [16, 32, 64, 64]  # ours: VGG16 encoder has 64, 128, 256, 512, 512
    convs: [2, 2, 3, 3]       # convolutions per module (VGG16: 2, 2, 3, 3, 3)
    input_size: [120, 160]    # fixed (H, W), px (6.2.4: 360x480, here scaled by 1/3)
    epochs: 20                # ours: CPU budget (the thesis fine-tuned in Caffe)
    batch_size: 8             # ours: images per step
    learning_rate: 0.002      # ours: Adam learning rate
    weight_decay: 0.0001      # ours: L2 weight decay
    val_fraction: 0.15        # ours: share of the training images held out for validation
  figure_examples: 6          # rows of the Figure 6.3 grid (count)

# section: geoloc
geoloc:                       # camera orientation by PSO against a DEM (thesis ch. 7)
  datasets: [geoloc]          # data sets with camera poses, priors and dem_path (7.2.1)
  model: svm                  # DCSI model (rules/dcsi.smk: svm | cnn); the thesis used the SVM (7.2.1)
  scores: [dcsi, dcsi_contrast, dcsi_reaches, oracle]
                              # dcsi: eq. 7.1 on the DCSI (the thesis); dcsi_contrast (ours):
                              #   DCSI on the skyline minus DCSI contrast_px rows below it
                              #   (robust to classifiers that score the whole sky high);
                              #   dcsi_reaches (ours, see reaches): the capped distance to the
                              #   DCSI's skyline against horizons of several reaches (haze);
                              #   oracle: eq. 7.1 on a Gaussian band around the true skyline
                              #   (the search alone, an upper bound)
  contrast_px: 16.0           # rows below the skyline whose DCSI dcsi_contrast subtracts, px (ours,
                              #   chosen on the 50 geoloc photos: docs/experiments.md)
  oracle_sigma_px: 2.0        # width (sigma) of the oracle's Gaussian band, px
  reaches:                    # score dcsi_reaches (ours; thesis 7.2.3's failures): in haze the
                              #   photo's skyline is a nearer ridge that the full-reach horizon
                              #   hides, so the search also runs on horizons marched only this
                              #   far and keeps the best (skyline.geoloc.search.pso_orientation_reaches;
                              #   docs/results.md, "Hazy horizons and a capped fitness")
    max_distance_m: [20000, 10000, 5000]  # reaches of the extra horizons, m, besides geoloc.max_distance_m
    cap_px: 10.0              # fitness: minus the capped distance to the DCSI's DP skyline, px
                              #   (a column counts at most cap_px; one without terrain cap_px)
    polish_deg: [0.5, 0.3, 0.5]  # then eq. 7.1 in this window around the winner, yaw / pitch / roll
                              #   half-widths, deg (sub-pixel); null = no polish
  radius_m: 40000             # half-width of the DEM patch around the GPS position, m (7.1.3)
  max_distance_m: 40000       # farthest terrain on the skyline, m (ours: as the geoloc photos'
                              #   renderer, synth.presets.geoloc.render.max_distance_m)
  n_azimuths: 7200            # panoramic profile samples over 360 deg (count; 0.05 deg, below a pixel)
  refraction: 0.13            # refraction coefficient k of the curvature drop (1 - k) d^2 / (2 R):
                              #   the standard terrestrial value; 0 = geometric curvature only; a
                              #   manifest column `refraction` overrides it per image
  interpolation: bilinear     # DEM surface between grid nodes: bilinear | triangle (mesh)
  resample: true              # true: resample the DEM onto the local metric grid (skyline.geoloc.dem,
                              #   the photos' surface); false: march the DEM's own grid
  window_deg: [15.0, 6.0, 6.0] # search window half-widths around the prior yaw, pitch, roll, deg
                              #   (7.1.2 gives no size; ours: 3 sigma of the geoloc priors' noise)
  pso:                        # 7.1.2 gives no constants: Clerc & Kennedy's constriction values
    n_particles: 30           # particles per swarm (count)
    n_iterations: 100         # iterations per swarm at most (count)
    inertia: 0.7298           # velocity inertia (Clerc & Kennedy)
    cognitive: 1.49618        # pull towards a particle's own best (Clerc & Kennedy)
    social: 1.49618           # pull towards the swarm's best (Clerc & Kennedy)
    max_velocity: 0.2         # largest step per iteration, share of the window width
    restarts: 3               # independent swarms, best kept (ours; the thesis's single swarm = 1;
                              #   measured: docs/experiments.md, "Chapter 7 search parameters")
    sweep_step_deg: 0.0       # > 0: seed the swarms from a coarse yaw / pitch grid of this step, deg;
                              #   0 = off (measured no gain: docs/experiments.md)
    sweep_keep: 8             # grid cells seeding the swarms when the sweep is on (count)
    patience: 10              # stop a swarm after this many iterations without a gain above
    tol: 1.0e-6               #   tol in fitness (0 = run every iteration; ours)
  ablation:                   # search variants measured against each other (table_7_search_*):
    thesis: {restarts: 1, patience: 0}                       # one swarm, every iteration
    restarts: {}                                             # the default above
    sweep: {restarts: 1, patience: 0, sweep_step_deg: 0.5}   # one swarm seeded by a sweep
  thresholds_deg: [0.5, 1.0]  # shares of images with every angle within these errors, deg
  figure_examples: 3          # rows of Figure 7.2 (count)
  failure_examples: 4         # rows of the failure figure (7.5; count)
  real:                       # chapter 7 on real photos (ours; rules geoloc_real*), when the data
                              #   set and the tiles are present; docs/geolocalization.md
    datasets: [ch1-dev]       # photos with GPS and focal length; their detected skyline is the
                              #   out-of-fold one of context_crossval (context.method)
    dem_dir: ../shared/data/dem/alps  # DEM rasters (.hgt, .hgt.zip, GeoTIFF any CRS, VRT), placed by extent
    radius_m: 80000           # DEM reach around the camera, m (7.1.3's patch); CH1 skylines reach ~80 km
    missing_tiles: void       # a needed tile absent: void = no terrain there (and the photo's
                              #   reference is rejected as "terrain outside the tiles"), error = stop
    min_distance_m: 300       # ignore terrain nearer than this, m (ours): one or two 90 m cells next
                              #   to a camera on a slope stand too high and hide the view
    eye_height_m: 1.7         # camera above the DEM at the GPS position, m (CH1 gives no altitude)
    trim: 0.2                 # share of worst columns left out of the trimmed skyline distance (7.2.3)
    cap_px: 25.0              # ours: the searches minimize the capped distance (a column counts
                              #   at most cap_px, one without terrain cap_px), px; null = the trimmed
                              #   one (trim). Chosen by grouped CV on ch1-dev among null / 10 / 15 / 25
                              #   (docs/geolocalization.md, "The cap")
    dcsi: true                # also the thesis's fitness: PSO on eq. 7.1 over the photo's DCSI
                              #   (geoloc.model, trained on the synthetic training set: never on
                              #   these photos) in the thesis window, rows "dcsi" of the tables
    distortion: false         # true (ours): also fit a radial lens distortion k1 (division model)
                              #   to every alignment; false = the thesis's pinhole camera (measured:
                              #   docs/experiments.md, "Chapter 7 options measured")
    focal_range: 0.1          # ours: every alignment also fits the focal length within +-this share
                              #   of the stated one (53 of the 98 CH1 photos carry the same 943 px);
                              #   null = the stated focal length (the thesis's camera). Chosen by
                              #   grouped CV by place (docs/experiments.md, "Chapter 7 options measured")
    reference_max_px: 3.0     # keep a reference orientation when the truth skyline aligns with
                              #   the DEM within this trimmed distance, px (and 80 % of its columns; ours)
    prior_sigma_deg: [5.0, 2.0, 2.0]  # sensor noise of the window search's prior (yaw, pitch,
                              #   roll), deg (ours: as the synthetic geoloc set), searched in window_deg
    thresholds_deg: [0.5, 1.0, 2.0]   # shares of reference photos within these angle errors, deg
    figure_examples: 6        # rows of the rendered-against-photographed figure (count)

# section: locate
locate:                       # the camera position from the skyline alone (ours; skyline locate,
                              #   rules/locate.smk; docs/geolocalization.md, "Where was it taken?")
  dem_dir: ../shared/data/dem/alps  # the region: the horizon index covers every 1x1 degree tile
                              #   of this folder (the stage runs when it exists)
  index:                      # the horizon index (skyline.geoloc.index; skyline index)
    spacing_m: 250.0          # grid spacing, m (ours: a 500 m grid steps over the narrow minima
                              #   of near ridges on CH1)
    reach_m: 40000.0          # how far each horizon is marched, m (ours: ranks CH1 candidates as
                              #   80 km does at half the cost)
    n_azimuths: 360           # azimuths over the circle (count; one a degree)
    eye_height_m: 1.7         # observer above the DEM ground, m (as geoloc.real.eye_height_m)
    refraction: 0.13          # refraction coefficient k of the curvature drop (as geoloc.refraction)
  datasets: [ch1-dev]         # photos with GPS and focal length located (when present)
  skylines: [truth, detected] # truth: the sky mask's skyline; detected: the out-of-fold skyline of
                              #   the context cross-validation (context.method, never trained on it)
  areas:                      # search areas of table_7_position: a prior of radius_km whose centre
                              #   lies up to offset_km from the GPS position (seeded), or the region
    prior_10km: {radius_km: 10.0, offset_km: 5.0}
    prior_30km: {radius_km: 30.0, offset_km: 15.0}
    region: {radius_km: null, offset_km: 0.0}
  shortlist: 30               # retrieved candidates verified (skyline.geoloc.locate.SHORTLIST)
  focal_range: 0.1            # the verification fits the focal length within +-this share (null: as given)

report:
  title: "skyline: reproduction of Ahmad, Machine Learning based Mountainous Skyline Detection and Visual Geo-Localization"
  examples: 4           # example images per figure grid (count)
