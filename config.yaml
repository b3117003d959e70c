# skyline configuration. Every parameter has the thesis value as its default; the
# comment cites the thesis section. Validated against config.schema.yaml before any
# job runs: an unknown key, a wrong type or an out-of-range value stops the run with
# a message naming the key.

seed: 0                 # master seed: same config + seed -> identical outputs
on_bad_input: error     # error: stop naming the file | skip: skip it and list it in the report

# Photo collections (ours; rules/collection.smk, not part of `all`):
#   snakemake --cores 2 detect_collection --config collection=DIR collection_shard=K
collection: null        # folder of photos, searched recursively (any image format)
collection_shard: 200   # mean photos per shard, one job each (content-defined: adding
                        #   photos reruns only the shards they join)
collection_method: default  # skyline.detect method (default: the shipped default)
collection_examples: 12 # least confident photos on the summary's contact sheet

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
  - name: ch1-dev       # 98 real CH1 photos (Baatz et al. 2012; thesis 4.1): sky masks, GPS,
    kind: ch1           #   focal length. For the full CH1 download, point path at its folder
    path: ../shared/data/ch1-dev
    optional: true
    split: {mode: all_test}   # real-data figures come from grouped cross-validation
    source: CH1 (Baatz et al., ECCV 2012)
    license: "CC BY-SA, Computer Vision and Geometry Group, ETH Zurich"

# Stage sections follow. Each belongs to one stage (rules/<stage>.smk).

# section: synth
# Synthetic scenes (skyline/synth, DESIGN "Data"): the embedded default data. Each preset
# plays the role of one thesis data set (4.1, 5.1, 5.2, 7.2.1) at the thesis resolution
# 519x1388 (4.1). Values [lo, hi] are drawn uniformly per scene; biomes / skies are
# categorical weights; keys left out take skyline.synth.DEFAULTS (documented there).
synth:
  height: 519           # thesis 4.1: all images 519x1388
  width: 1388
  realism:              # realism report (rules/synth.smk, skyline.synth.realism)
    n_images: 12        # images measured per data set
    band_px: 12         # height of the sky / ground bands beside the skyline
    gallery_per_dataset: 3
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
  sigma: 2.0            # Canny sigma of the MSEE sweep (3.1.1: "sigma = 2 ... optimal")
  high_min: 0.05        # high threshold swept 0.05 .. 0.95 (3.1.1)
  high_max: 0.95
  high_step: 0.05
  low_ratio: 0.4        # low threshold = 0.4 x high (3.1.1)
  k: 3                  # MSEE: an edge in more than k of the maps (eq. 3.1, k = 3)
  msee_variant: thesis  # thesis: sum > k (eq. 3.1) | consecutive: k consecutive maps (3.1.1 text)
  baseline_sigma: 1.4142135623730951  # "plain Canny" of Table 4.1: MATLAB edge(I, 'canny')
  baseline_percent_not_edges: 0.7     #   defaults (sigma sqrt 2, automatic thresholds)
  table_datasets: [basalt, web, web-dev10]   # Table 4.1 rows (absent sets are skipped)
  figure_dataset: basalt                     # Figures 3.1, 3.3, 3.6
# section: sampling
sampling:               # training key points (3.1.2, 4.1)
  n_pos: 343            # positives per training image, uniform along the truth (4.1)
  n_neg: 343            # negatives per image, random non-horizon MSEE edges (4.1)
  margin: 5             # negatives lie more than this many rows from the truth (6.2.1)
# section: features
features:               # descriptors on 16x16 windows (3.1.3), vlfeat definitions
  descriptors: [sift, lbp, hog, sift-lbp, sift-hog, lbp-hog, sift-lbp-hog]  # Table 4.2 rows
# section: dp
dp:                     # multi-stage graph (2.1.1, 3.3.1)
  delta: 1              # neighbourhood of a node in the next stage (3.5.3: delta = 1)
  link_weight: 1.0      # link cost |i - k| (eq. 2.3)
  intra_stage: false    # links within a stage (4.4.2 variant; the thesis runs without)
# section: lie
lie:                    # Lie et al. [3] baseline (2.1.1)
  delta: 1              # as in Figure 2.1 (the thesis gives no other value)
  tog: 4                # tolerance of gap, as in Figure 2.1
  edge_cost: 1.0        # low cost l of an edge node (eq. 2.2)
  dummy_cost: 10.0      # "high cost" of a gap-filling dummy node
  fallback_cost: 1000000.0  # non-edge cost when no finite path exists (eq. 2.2 has infinity)
  canny_sigma: 1.4142135623730951   # edge map: MATLAB edge(I, 'canny') defaults
  canny_percent_not_edges: 0.7
# section: costs
costs:                  # nodal costs of the edge-based method (3.3), Table 4.3
  w1: 0.5               # G_r weight (eq. 3.8, w1 = 0.5)
  w2: 0.5               # scores + G_r weight (eq. 3.11, w2 = 0.5)
  gradient_sigma: 2.0   # smoothing of the gradient Gamma (eq. 3.6), as the MSEE Canny
  tog: 4                # gap filling on the classified edges (3.2.2), as Lie et al.
  edge_cost: 1.0        # l on E_+ (eq. 3.4)
  dummy_cost: 10.0
  table_datasets: [basalt, web, web-dev10]   # Table 4.3 columns (basalt: test split)
  failure_examples: 4   # Lie et al. failures shown (Figures 4.3 / 4.5)
# section: edge_svm
edge_svm:               # edge classifiers (3.1.3, 4.2.2)
  train_dataset: basalt # the 9 Basalt Hills training images (4.1)
  descriptor: sift-hog  # the chosen classifier (4.2.2: SIFT-HOG)
  C: 1.0                # linear SVM on standardized features (MATLAB svmtrain defaults)
  max_iter: 20000
  cv_dataset: basalt    # 5-fold CV: 9 train / 36 test images per fold (4.2.2)
  n_folds: 5
  eval_tolerance: 2     # an MSEE pixel within 2 rows of the truth is a horizon edge
  eval_max_neg: 1500    # non-horizon MSEE pixels evaluated per test image (random subset)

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
  epochs: 40
  batch_size: 64
  lr: 0.01              # Adam
  weight_decay: 0.0
  max_patches: 10000    # ours, CPU budget: larger training sets are subsampled (seeded)
# section: dcsi
dcsi:
  train_dataset: basalt # "only 9 images for training" of Basalt Hills (3.4.1, 4.1)
  score_norm:           # scores "normalized in the interval [0, 1]" (3.5.1; how is not said):
    svm: sigmoid        # Platt-scaled decision values (measured best on real photos)
    cnn: minmax         # logits rescaled per image (the CNN's probabilities saturate)
  m: 75                 # mDCSI keeps the m highest scores per column: 50-100 (3.5.2)
  c: 0.0                # "a very low score c" for the other pixels (eq. 3.13)
  delta: 1              # nodes i-1, i, i+1 of the next stage (3.5.3)
  link_weight: 0.0      # 3.5.3 text: links "with zero costs"; eq. 3.15 writes |i-k| (= 1.0)
  table_datasets: [basalt, web, web-dev10, alps5]   # columns of Tables 4.4-4.6 (when present)
  figure_datasets: [web, web-dev10]                 # Figures 3.9 / 4.2
  figure_images: 3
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
  boost: 0.5            # b of eqs. 4.2 / 4.3: no value in the thesis; of 0.2 / 0.5 / 1.0, 0.5
                        # was best or equal on web-dev10 (with link_weight 0)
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
context:                # context-aware detector (ours, beyond the thesis; skyline.context):
                        # a small sky network on the downscaled photo adds a band cost to the
                        # DP, and gives the verdict and the extent (rules/context.smk)
  datasets: [ch1-dev, web-dev10, alps5]  # real photos it is trained and cross-validated on
  radius_m: 2000        # photos within this distance share a place group, so one fold
  n_folds: 5            # grouped cross-validation: every real-photo figure comes from it
  method: ctx+cnn-dcsi+msee   # the base cost: the shipped thesis default (4.5.5)
  weight: 0.05          # weight of the band cost against the base cost: chosen by nested grouped CV
                        #   over weight_grid (results/tables/table_context_weight.parquet). With the
                        #   DCSI on the CLAHE grey (patches.clahe_clip) every fold picks 0.05 on the
                        #   other folds (0.2 before it, when three folds picked 0.2 and two 0.15).
                        #   At 0.5 a confidently wrong network overrides a clear ridge
  weight_grid: [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5]  # band weights of the nested CV (rule context_crossval)
  tau: 8.0              # nats (network pixels) above margin at which the band cost is 1
  margin: 8.0           # nats above a column's best split that cost nothing (the DCSI and edges
                        #   place the skyline inside). weight / tau / margin / base method chosen
                        #   on the out-of-fold maps of the largest fold (52 CH1 photos of one place)
  flip: true            # average the network's map with that of the mirrored photo (+12 ms;
                        #   largest fold: mean error 8.5 -> 8.0 px)
  threshold: 0.5        # confidence of the `horizon` verdict
  agreement_floor: 0.85 # path / network agreement mapped to confidence 0 (1.0 -> 1)
  no_horizon_share: 0.9 # no_horizon only when this share of columns holds no skyline:
  confident: 0.9        #   no pixels (3 %) of confident sky (p >= 0.9) or of confident ground
                        #   (p <= 0.1). Largest fold: crops answered no_horizon 61 -> 91 %, no
                        #   photo lost (null: the 0.5 level, the previous rule)
  min_run: 0.05         # the extent is cut only at side runs of at least this share of the width
  evidence_nats: 128   # the DCSI and MSEE are computed only within this many nats of the network's
                        #   best split (skyline.context.evidence_region; null: the whole photo)
  basin_nats: 8         # ... and within this many nats of the split cost's other local minima (the
                        #   network's second split: with a band weight of 0.25 the path may take it).
                        #   Real photos, grouped CV: CH1 mean 8.5 px with 128 nats alone (the hazy
                        #   dsc02715 loses its ridge), 7.0 px with the basins, as with 256 nats or
                        #   the whole photo; 46 % of a Web photo's pixels (256 nats: 66 %, 18 % slower)
  intra_stage: true     # the DP may also walk up or down inside a column (thesis 4.4.2's variant), so
                        #   a cliff steeper than one row per column is followed, not cut across.
                        #   Out-of-fold costs, weight 0.2: CH1 full width 5.7 -> 5.3 px, median
                        #   1.88 -> 1.55 px, within 1.5 px 42 -> 49 % (28 photos better, 2 worse)
  baseline: default     # the shipped thesis method the context method must beat to become the default
  failure_examples: 6   # photos in the gallery of the worst real failures
  patches:              # the DCSI's patch CNN (3.4.1) of the ctx method, trained on the key points
                        #   (config sampling: 343 + 343 a photo, negatives on the MSEE edges) of
                        #   the real photos, one per fold (rule context_fold_cnn); other settings
                        #   as config cnn. The thesis's CNN is trained on rendered scenes
    epochs: 40          # as config cnn (20: the same within the spread, CH1 5.8 px either way)
    max_patches: 0      # every key point (about 66 000 a fold)
    clahe_clip: 2.0     # its patches are cut from the grey after CLAHE (8x8 tiles, clip 2; ours), in
                        #   training and in detect: a faint far ridge gets the contrast of a near one.
                        #   Out-of-fold, nested band weight: CH1 5.36 -> 4.41 px, < 5 px 77.6 -> 81.6 %;
                        #   null: the plain grey
  train:                # SkyContextNet training (ours; from scratch on the CPU)
    work_width: 384     # photos are classified at this width. 256 -> 384, grouped CV: CH1 < 5 px
                        #   74 -> 78 %, median 2.11 -> 1.93 px; web-dev10 0.23 -> 0.29 px; crops
                        #   no_horizon 90 -> 86 % (README, "Real photos")
    widths: [16, 24, 32, 48, 64]
    crop: [192, 288]    # training crops, the same share of the photo at 384 as 128x192 at 256
    pure_share: 0.2     # share of crops without a horizon (all sky / all ground bands)
    cloud_share: 0.5    # share of crops with clouds painted into their sky (skyline.context.paint_clouds)
    haze_share: 0.3     # share of crops with haze over the ground below the skyline (paint_haze);
                        #   largest fold (52 CH1 photos of one place): mean 13.6 -> 9.1 px, < 5 px 62 -> 67 %
    scale_range: [0.8, 1.25]
    batch_size: 12
    steps: 4000         # largest fold: 2000 -> 4000 steps, mean 9.1 -> 8.6 px, < 5 px 67 -> 73 %
    learning_rate: 0.004
    weight_decay: 0.0001
    precision: float32  # bfloat16: the forward pass under CPU autocast, 1.6-1.8x faster trainings on
                        #   AMX CPUs. Measured on folds 0 and 3 (67 photos): < 5 px 73 / 60 % against
                        #   77 / 60 %, mean 8.8 / 8.9 px against 7.2 / 7.1 px (a few hard photos
                        #   flip, within the run-to-run spread, but worse on both): not the default

# section: verify
verify:                 # verification, no-horizon and partial horizons (thesis 4.5.7, 5)
  train_dataset: web    # Gaussian classifiers trained on the Web set's paths (4.5.7)
  test_dataset: [ch1-dev, alps]  # ... and tested on CH1 (the real photos when present, else the
                        #   synthetic Switzerland role): Table 4.7
  method: svm-dcsi+canny  # the fusion paths verified in 4.5.7 ("cost follows from eq. 4.2")
  good_error_px: 5.0    # good solution: eq. 4.1 error <= 5 px, faulty above (4.5.7)
  priors: equal         # class priors (none in the thesis): equal (MATLAB classify's default) | empirical
  covariance: full      # per-class covariances (quadratic) | pooled (one shared); not in the thesis
  threshold: 0.5        # confidence of the `horizon` verdict (Bayes decision)
  nohorizon_dataset: nohorizon   # 5.1: images without a horizon, all should be rejected
  nohorizon_method: svm-mdcsi    # 5.1: "DCSIs ... based on the original edge-less approach"
  nohorizon_reference: alps      # true-horizon images whose wrong rejections are counted
  partial_dataset: partial       # 5.2 (the thesis finds 35 of 40)
  partial_model: svm    # the classifier whose mDCSI gives the extent (5.2: edge-less)
  window: 3             # 1x3 averaging of the mDCSI column means (5.2)
  rel_level: 0.5        # ours (no value in 5.2): a local maximum counts from lo + 0.5 (hi - lo)
  min_contrast: 0.25    # ours: a profile with (hi - lo) / hi below it spans the full width
  snap: peak            # 5.2: end points at the local maxima | level (ours: walk out to the level)
  found_min_overlap: 0.5  # ours: found = extent IoU >= 0.5 and error <= good_error_px on it
  detect_methods: [svm-dcsi+canny, svm-mdcsi]  # 3-class verifiers (good / faulty / no_horizon) for `skyline detect`
  figure_images: 3      # example rows of Figures 5.1 - 5.4

# section: segment
segment:                # sky segmentation: DCSI against FCN, SegNet and ALE (thesis 6)
  train_dataset: alps   # CH1 role: every method trains on its training split (6.3.1)
  test_datasets: [alps, alps5, web-dev10]  # test splits of these, when present (6.3.1)
  methods: [dcsi, ale, fcn8s, fcn32s, segnet]  # Table 6.1 rows we can train (also: fcn16s)
  crossval:                   # Tables 6.1 - 6.3 on real photos, trained on them (6.2: CH1)
    datasets: [ch1-dev]       # real sets with sky masks (absent sets are skipped)
    methods: [dcsi, ale, fcn8s, fcn32s, segnet]
    n_folds: 5                # folds of whole camera places
    radius_m: 2000            # photos within this distance share a place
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
    work_width: 200           # ours: images are classified at this width
    n_rectangles: 200         # random context rectangles (6.2.2: 200)
    rect_max_frac: 0.25       # ours: rectangle sizes / offsets, share of the image
    samples_per_image: 1000   # ours: training pixels per image (half sky, half ground)
    n_trees: 50               # ours: extremely randomized trees of the pixel classifier
    max_depth: 16             # ours
    delta: 10                 # ours: DP neighbourhood, working-resolution rows
    link_weight: 0.5          # ours: smoothness cost per row of jump
    grad_weight: 5.0          # ours: reward for a gradient orthogonal to the skyline
  fcn:                        # FCN-8s/16s/32s-style, from scratch (6.1.2; no pretrained weights)
    widths: [16, 32, 48, 64, 96]  # ours: VGG16 has 64, 128, 256, 512, 512
    head: 128                 # ours: conv6/conv7 channels (VGG16: 4096)
    dropout: 0.5              # dropout after conv6 / conv7 (6.1.2: 50%)
    work_width: 256           # ours: images resized to this width, aspect kept (any size)
    epochs: 20                # ours: CPU budget (the thesis fine-tuned in Caffe)
    batch_size: 8
    learning_rate: 0.002
    weight_decay: 0.0001
    val_fraction: 0.15
  segnet:                     # SegNet-style encoder-decoder, from scratch (6.1.3)
    widths: [16, 32, 64, 64]  # ours: VGG16 encoder has 64, 128, 256, 512, 512
    convs: [2, 2, 3, 3]       # convolutions per module (VGG16: 2, 2, 3, 3, 3)
    input_size: [120, 160]    # fixed (H, W) (6.2.4: 360x480, here scaled by 1/3)
    epochs: 20                # ours: CPU budget (the thesis fine-tuned in Caffe)
    batch_size: 8
    learning_rate: 0.002
    weight_decay: 0.0001
    val_fraction: 0.15
  figure_examples: 6          # rows of the Figure 6.3 grid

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
  contrast_px: 16.0           # measured on the 50 geoloc photos: 8 -> 0.86, 16 -> 0.89,
                              #   24 -> 0.84 of images with every angle within 1 deg
  oracle_sigma_px: 2.0        # width of the oracle band (rows)
  reaches:                    # score dcsi_reaches (ours; thesis 7.2.3's failures): in haze the
                              #   photo's skyline is a nearer ridge that the full-reach horizon
                              #   hides, so the search also runs on horizons marched only this
                              #   far and keeps the best (skyline.geoloc.search.localize_reaches)
    max_distance_m: [20000, 10000, 5000]  # besides geoloc.max_distance_m
    cap_px: 10.0              # fitness: minus the capped distance to the DCSI's DP skyline
                              #   (a column counts at most cap_px; one without terrain cap_px)
    polish_deg: [0.5, 0.3, 0.5]  # then eq. 7.1 in this window around the winner (sub-pixel);
                              #   null = no polish
  radius_m: 40000             # half-width of the DEM patch around the GPS position (7.1.3)
  max_distance_m: 40000       # farthest terrain on the skyline (as the geoloc photos' renderer,
                              #   synth.presets.geoloc.render.max_distance_m)
  n_azimuths: 7200            # panoramic profile samples (0.05 deg, below a pixel)
  refraction: 0.13            # standard terrestrial refraction (0 = geometric curvature only);
                              #   a manifest column `refraction` overrides it per image
  interpolation: bilinear     # DEM surface between grid nodes: bilinear | triangle (mesh)
  resample: true              # true: resample the DEM onto the local metric grid (skyline.geoloc.dem,
                              #   the photos' surface); false: march the DEM's own grid
  window_deg: [15.0, 6.0, 6.0] # search window half-widths around the prior yaw, pitch, roll
                              #   (7.1.2 gives no size; 3 sigma of the geoloc priors' noise)
  pso:                        # 7.1.2 gives no constants: Clerc & Kennedy's constriction values
    n_particles: 30
    n_iterations: 100
    inertia: 0.7298
    cognitive: 1.49618
    social: 1.49618
    max_velocity: 0.2         # fraction of the window width per iteration
    restarts: 3               # independent swarms, best kept. Measured on 23 geoloc poses at
                              #   519x1388 (search alone, oracle band): 1 swarm 22/23 within
                              #   0.1 deg, 3 swarms 23/23; the thesis's single swarm = 1
    sweep_step_deg: 0.0       # > 0: seed the swarms from a coarse yaw/pitch grid; measured:
                              #   no gain (22/23), so off
    sweep_keep: 8
    patience: 10              # stop a swarm after this many iterations without a gain above
    tol: 1.0e-6               #   tol (0 = run every iteration); cuts ~45% of the evaluations
  ablation:                   # search variants measured against each other (table_7_search_*):
    thesis: {restarts: 1, patience: 0}                       # one swarm, every iteration
    restarts: {}                                             # the default above
    sweep: {restarts: 1, patience: 0, sweep_step_deg: 0.5}   # one swarm seeded by a sweep
  thresholds_deg: [0.5, 1.0]  # shares of images with every angle within these errors
  figure_examples: 3          # rows of Figure 7.2
  failure_examples: 4         # rows of the failure figure (7.5)
  real:                       # chapter 7 on real photos (issue 13; rules geoloc_real*), when the
                              #   data set and the tiles are present (like the other real sets)
    datasets: [ch1-dev]       # photos with GPS and focal length; their detected skyline is the
                              #   out-of-fold one of context_crossval (context.method)
    dem_dir: ../shared/data/dem/alps  # DEM rasters (.hgt, .hgt.zip, GeoTIFF any CRS, VRT), placed by extent
    radius_m: 80000           # DEM reach around the camera (7.1.3's patch); CH1 skylines reach ~80 km
    missing_tiles: void       # a needed tile absent: void = no terrain there (and the photo's
                              #   reference is rejected as "terrain outside the tiles"), error = stop
    min_distance_m: 300       # ignore terrain nearer than this: one or two 90 m cells next to a
                              #   camera on a slope stand too high and hide the view
    eye_height_m: 1.7         # camera above the DEM at the GPS position (CH1 gives no altitude)
    trim: 0.2                 # share of worst columns left out of the skyline distance (7.2.3)
    cap_px: 25.0              # ours: the searches minimize the capped distance (a column counts
                              #   at most cap_px, one without terrain cap_px); null = the trimmed
                              #   one (trim). Chosen by grouped CV on ch1-dev among null / 10 /
                              #   15 / 25 (every fold: 25); out of fold no prior: median 4.76 px
                              #   to the truth, 60 % within 6 px (trimmed: 4.97 px, 58 %)
    dcsi: true                # also the thesis's fitness: PSO on eq. 7.1 over the photo's DCSI
                              #   (geoloc.model, trained on the synthetic training set: never on
                              #   these photos) in the thesis window, rows "dcsi" of the tables
    distortion: false         # true (ours): also fit a radial lens distortion k1 (division model)
                              #   to every alignment. Measured on ch1-dev: median distance to the
                              #   truth 4.97 -> 4.75 px, within 6 px 58 -> 57 %, references 66 -> 73,
                              #   2x the search time: off, the thesis's pinhole camera
    focal_range: 0.1          # ours: every alignment also fits the focal length within +-10 %
                              #   of the stated one (53 of the 98 photos carry the same 943 px);
                              #   null = the stated focal length (the thesis's camera). On
                              #   ch1-dev: render floor (truth skyline, eq. 7.3) median 4.36 ->
                              #   3.40 px, within 6 px 77 -> 82 %; no prior 4.61 -> 4.12 px,
                              #   61 -> 67 %; references 66 -> 78; +0.1 s per search. Grouped
                              #   CV by place among null / 0.05 / 0.1 / 0.15 with this release's
                              #   skylines: 4 folds pick 0.1, one 0.05; out of fold no prior
                              #   4.21 px, 71 % within 6 px (null: 4.58 px, 63 %)
    reference_max_px: 3.0     # keep a reference orientation when the truth skyline aligns with
                              #   the DEM within this trimmed distance (and 80 % of its columns)
    prior_sigma_deg: [5.0, 2.0, 2.0]  # sensor noise of the window search's prior (yaw, pitch,
                              #   roll; as the synthetic geoloc set), searched in window_deg
    thresholds_deg: [0.5, 1.0, 2.0]   # shares of reference photos within these angle errors
    figure_examples: 6        # rows of the rendered-against-photographed figure

report:
  title: "skyline: reproduction of Ahmad, Machine Learning based Mountainous Skyline Detection and Visual Geo-Localization"
  examples: 4           # example images per figure grid
