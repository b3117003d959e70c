$schema: "https://json-schema.org/draft/2020-12/schema"
$id: "https://skyline.invalid/config.schema.yaml"
title: skyline configuration
description: >
  Validated in rules/common.smk before any job runs (skyline.config.validate_config).
type: object
additionalProperties: false
required: [seed, datasets]
properties:
  seed:
    type: integer
    minimum: 0
    description: master seed; same config and seed give identical outputs
  on_bad_input:
    enum: [error, skip]
    default: error
  collection:
    type: [string, "null"]
    description: folder of photos for the target detect_collection (searched recursively)
  collection_shard:
    type: integer
    minimum: 1
    description: mean number of photos per collection shard (one job each)
  collection_method:
    type: string
    pattern: "^(default|(ctx\\+)?(svm|cnn)-(dcsi|mdcsi)(\\+(canny|msee|gr))?|ctx\\+bnd\\+(canny|msee))$"
    description: the skyline.detect method of detect_collection
  collection_examples:
    type: integer
    minimum: 0
    maximum: 40
    description: least confident photos on the collection's contact sheet
  datasets:
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [name, kind]
      properties:
        name:
          type: string
          pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"
        kind:
          enum: [synthetic, thesis-gt, sky-mask, ch1, csv, geopose3k]
        preset:
          type: string
          description: synthetic only; a key of synth.presets
        n_images:
          type: integer
          minimum: 1
        path:
          type: string
          description: folder of a real data set, relative to the repository
        optional:
          type: boolean
          default: false
          description: skip the data set (listed in the report) when its path is absent
        images:
          type: string
          description: "thesis-gt / csv: sub-folder with the photos (default images)"
        ground_truth:
          type: string
          description: "thesis-gt: sub-folder with the red-line images (default ground_truth); csv: the CSV file (default ground_truth.csv)"
        image_name:
          type: string
          description: "sky-mask / geopose3k: photo file name inside each folder (default: first of original.png, photo.jpg, photo.png)"
        mask_name:
          type: string
          description: "sky-mask / geopose3k: mask file name inside each folder (default mask.png)"
        sky_value:
          type: integer
          minimum: 0
          maximum: 65535
          default: 0
          description: mask value that means sky (CH1 / GeoPose3K use 0)
        mask_threshold:
          type: integer
          minimum: 1
          maximum: 255
          default: 128
          description: "ch1: mask values >= this are ground (CH1 masks: 0 = sky, 255 = ground)"
        source:
          type: string
        license:
          type: string
        split:
          type: object
          additionalProperties: false
          required: [mode]
          properties:
            mode:
              enum: [all_test, all_train, random, list]
            n_train:
              type: integer
              minimum: 0
            fraction:
              type: number
              minimum: 0
              maximum: 1
            train_ids:
              type: array
              items: {type: string}
      allOf:
        - if: {properties: {kind: {const: synthetic}}}
          then: {required: [preset, n_images]}
          else: {required: [path]}
  # section: synth
  synth:
    type: object
    additionalProperties: false
    description: synthetic scenes (skyline/synth); keys left out of a preset take skyline.synth.DEFAULTS
    properties:
      height: {type: integer, minimum: 16, default: 519, description: image height (thesis 4.1)}
      width: {type: integer, minimum: 16, default: 1388, description: image width (thesis 4.1)}
      realism:
        type: object
        additionalProperties: false
        properties:
          n_images: {type: integer, minimum: 1, default: 12}
          band_px: {type: integer, minimum: 1, default: 12}
          gallery_per_dataset: {type: integer, minimum: 1, default: 3}
      presets:
        type: object
        additionalProperties: {$ref: "#/properties/synth/$defs/preset"}
    $defs:
      num_or_range:
        oneOf:
          - {type: number}
          - {type: array, items: {type: number}, minItems: 2, maxItems: 2}
      fraction_or_range:
        oneOf:
          - {type: number, minimum: 0, maximum: 1}
          - {type: array, items: {type: number, minimum: 0, maximum: 1}, minItems: 2, maxItems: 2}
      weights:
        type: object
        minProperties: 1
        additionalProperties: {type: number, minimum: 0}
      preset:
        type: object
        additionalProperties: false
        properties:
          name: {type: string, pattern: "^[A-Za-z0-9_-]+$", description: image id prefix}
          kind: {enum: [normal, nohorizon, partial, geoloc]}
          terrain:
            type: object
            additionalProperties: false
            properties:
              source: {enum: [procedural, dem]}
              size: {type: integer, enum: [128, 256, 512, 1024, 2048]}
              spacing_m: {type: [number, "null"], exclusiveMinimum: 0}
              relief_m: {$ref: "#/properties/synth/$defs/num_or_range"}
              base_m: {$ref: "#/properties/synth/$defs/num_or_range"}
              ridged: {$ref: "#/properties/synth/$defs/fraction_or_range"}
              roughness: {$ref: "#/properties/synth/$defs/fraction_or_range"}
              warp: {$ref: "#/properties/synth/$defs/fraction_or_range"}
              terraces: {$ref: "#/properties/synth/$defs/num_or_range"}
              images_per_terrain: {type: integer, minimum: 1}
              feature_m: {$ref: "#/properties/synth/$defs/num_or_range"}
              path: {type: [string, "null"], description: "dem: any raster GDAL reads (SRTM .hgt / .hgt.zip, GeoTIFF in any CRS, VRT)"}
              radius_m: {type: number, exclusiveMinimum: 0}
              lat_range: {type: [array, "null"], items: {type: number}, minItems: 2, maxItems: 2}
              lon_range: {type: [array, "null"], items: {type: number}, minItems: 2, maxItems: 2}
          camera:
            type: object
            additionalProperties: false
            properties:
              height_m: {$ref: "#/properties/synth/$defs/num_or_range"}
              fov_deg: {$ref: "#/properties/synth/$defs/num_or_range"}
              roll_sigma_deg: {type: number, minimum: 0}
              skyline_at: {$ref: "#/properties/synth/$defs/fraction_or_range"}
              pitch_limit_deg: {type: number, minimum: 0, maximum: 89}
              viewpoint: {type: array, items: {type: number, minimum: 0, maximum: 1}, minItems: 2, maxItems: 2}
              openness: {type: number, minimum: 0}
              nohorizon_margin_deg: {$ref: "#/properties/synth/$defs/num_or_range"}
              partial_fraction: {type: array, items: {type: number, minimum: 0, maximum: 1}, minItems: 2, maxItems: 2}
          prior_sigma_deg:
            type: object
            additionalProperties: false
            properties:
              yaw: {type: number, minimum: 0}
              pitch: {type: number, minimum: 0}
              roll: {type: number, minimum: 0}
          biomes: {$ref: "#/properties/synth/$defs/weights"}
          skies: {$ref: "#/properties/synth/$defs/weights"}
          treeline: {$ref: "#/properties/synth/$defs/num_or_range"}
          snowline: {$ref: "#/properties/synth/$defs/num_or_range"}
          treeline_m: {$ref: "#/properties/synth/$defs/num_or_range"}
          snowline_m: {$ref: "#/properties/synth/$defs/num_or_range"}
          snow_slope: {$ref: "#/properties/synth/$defs/num_or_range"}
          rock_slope: {$ref: "#/properties/synth/$defs/num_or_range"}
          forest_density: {$ref: "#/properties/synth/$defs/fraction_or_range"}
          tree_height_m: {$ref: "#/properties/synth/$defs/num_or_range"}
          dryness: {$ref: "#/properties/synth/$defs/fraction_or_range"}
          weather:
            type: object
            additionalProperties: false
            properties:
              cloud_prob: {type: number, minimum: 0, maximum: 1}
              cloud_cover: {$ref: "#/properties/synth/$defs/fraction_or_range"}
              cirrus_prob: {type: number, minimum: 0, maximum: 1}
              ridge_cloud_prob: {type: number, minimum: 0, maximum: 1}
              fog_prob: {type: number, minimum: 0, maximum: 1}
              fog_density: {$ref: "#/properties/synth/$defs/num_or_range"}
              visibility_km: {$ref: "#/properties/synth/$defs/num_or_range"}
              sun_el_deg: {$ref: "#/properties/synth/$defs/num_or_range"}
          camera_fx:
            type: object
            additionalProperties: false
            properties:
              strength: {type: number, minimum: 0, maximum: 2}
          render:
            type: object
            additionalProperties: false
            properties:
              max_distance_m: {type: number, exclusiveMinimum: 0}
              refraction: {type: number, minimum: 0, maximum: 1}
  # section: edges
  edges:
    type: object
    additionalProperties: false
    properties:
      sigma: {type: number, exclusiveMinimum: 0}
      high_min: {type: number, exclusiveMinimum: 0, maximum: 1}
      high_max: {type: number, exclusiveMinimum: 0, maximum: 1}
      high_step: {type: number, exclusiveMinimum: 0, maximum: 1}
      low_ratio: {type: number, minimum: 0, exclusiveMaximum: 1}
      k: {type: integer, minimum: 0}
      msee_variant: {enum: [thesis, consecutive]}
      baseline_sigma: {type: number, exclusiveMinimum: 0}
      baseline_percent_not_edges: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      table_datasets: {type: array, items: {type: string}}
      figure_dataset: {type: string}
  # section: sampling
  sampling:
    type: object
    additionalProperties: false
    properties:
      n_pos: {type: integer, minimum: 1}
      n_neg: {type: integer, minimum: 1}
      margin: {type: number, minimum: 0}
      flip: {type: boolean}
  # section: features
  features:
    type: object
    additionalProperties: false
    properties:
      descriptors:
        type: array
        minItems: 1
        items: {enum: [sift, lbp, hog, sift-lbp, sift-hog, lbp-hog, sift-lbp-hog]}
  # section: dp
  dp:
    type: object
    additionalProperties: false
    properties:
      delta: {type: integer, minimum: 0}
      link_weight: {type: number, minimum: 0}
      intra_stage: {type: boolean}
  # section: lie
  lie:
    type: object
    additionalProperties: false
    properties:
      delta: {type: integer, minimum: 0}
      tog: {type: integer, minimum: 0}
      edge_cost: {type: number, minimum: 0}
      dummy_cost: {type: number, minimum: 0}
      fallback_cost: {type: number, exclusiveMinimum: 0}
      canny_sigma: {type: number, exclusiveMinimum: 0}
      canny_percent_not_edges: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
  # section: costs
  costs:
    type: object
    additionalProperties: false
    properties:
      w1: {type: number, minimum: 0, maximum: 1}
      w2: {type: number, minimum: 0, maximum: 1}
      gradient_sigma: {type: number, exclusiveMinimum: 0}
      tog: {type: integer, minimum: 0}
      edge_cost: {type: number, minimum: 0}
      dummy_cost: {type: number, minimum: 0}
      table_datasets: {type: array, items: {type: string}}
      failure_examples: {type: integer, minimum: 1}
  # section: edge_svm
  edge_svm:
    type: object
    additionalProperties: false
    properties:
      train_dataset: {type: string}
      descriptor: {enum: [sift, lbp, hog, sift-lbp, sift-hog, lbp-hog, sift-lbp-hog]}
      C: {type: number, exclusiveMinimum: 0}
      max_iter: {type: integer, minimum: 1}
      cv_dataset: {type: string}
      n_folds: {type: integer, minimum: 2}
      eval_tolerance: {type: number, minimum: 0}
      eval_max_neg: {type: integer, minimum: 1}
  # section: patches
  patches:
    type: object
    additionalProperties: false
    properties:
      normalization: {enum: [global, minmax, zscore]}
  # section: svm
  svm:
    type: object
    additionalProperties: false
    properties:
      C: {type: number, exclusiveMinimum: 0}
  # section: cnn
  cnn:
    type: object
    additionalProperties: false
    properties:
      activation: {enum: [sigmoid, tanh, relu]}
      epochs: {type: integer, minimum: 1}
      batch_size: {type: integer, minimum: 1}
      lr: {type: number, exclusiveMinimum: 0}
      weight_decay: {type: number, minimum: 0}
      max_patches: {type: integer, minimum: 0}
  # section: dcsi
  dcsi:
    type: object
    additionalProperties: false
    properties:
      train_dataset: {type: string}
      score_norm:
        oneOf:
          - {enum: [minmax, sigmoid]}
          - type: object
            additionalProperties: false
            required: [svm, cnn]
            properties:
              svm: {enum: [minmax, sigmoid]}
              cnn: {enum: [minmax, sigmoid]}
      m: {type: integer, minimum: 1}
      c: {type: number}
      delta: {type: integer, minimum: 0}
      link_weight: {type: number, minimum: 0}
      table_datasets: {type: array, items: {type: string}}
      figure_datasets: {type: array, items: {type: string}}
      figure_images: {type: integer, minimum: 1}
      table_4_4: {type: object, additionalProperties: {type: string}}
      table_4_5: {type: object, additionalProperties: {type: string}}
  # section: fusion
  fusion:
    type: object
    additionalProperties: false
    properties:
      classifiers:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [svm, cnn]}
      kinds:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [canny, msee, gr]}
      map: {enum: [dcsi, mdcsi]}
      boost: {type: number, minimum: 0}
      w2: {type: number, minimum: 0, maximum: 1}
      canny: {type: object}
      msee: {type: object}
      gr: {type: object}
      alps_dataset:
        description: the CH1-role set of Figure 4.12; a list takes the first available
        oneOf: [{type: string}, {type: array, minItems: 1, items: {type: string}}]
      figure_dataset: {type: string}
      table_4_6: {type: object, additionalProperties: {type: string}}
  # section: detect
  detect:
    type: object
    additionalProperties: false
    properties:
      train_sets:
        type: array
        minItems: 1
        items: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*(\\+[A-Za-z0-9][A-Za-z0-9_.-]*)*$"}
      methods:
        type: array
        minItems: 1
        items: {type: string, pattern: "^(svm|cnn)-(dcsi|mdcsi)(\\+(canny|msee|gr))?$"}
      select_on: {type: array, items: {type: string}}
      fallback_select: {type: string}
      verifier_datasets: {type: array, minItems: 1, items: {type: string}}
      verifier_splits: {type: array, minItems: 1, items: {enum: [train, test]}}
      partial: {type: boolean}
  # section: context
  context:
    type: object
    additionalProperties: false
    description: context-aware detector (ours; skyline.context, rules/context.smk)
    properties:
      datasets: {type: array, items: {type: string}, description: real data sets to train and cross-validate on}
      radius_m: {type: number, exclusiveMinimum: 0}
      n_folds: {type: integer, minimum: 2}
      method: {type: string, pattern: "^ctx\\+", description: "a ctx+ method of skyline.detect"}
      weight: {type: number, minimum: 0}
      weight_grid: {type: array, minItems: 1, items: {type: number, minimum: 0}, description: "band weights of the nested grouped CV of rule context_crossval"}
      tau: {type: number, exclusiveMinimum: 0}
      margin: {type: number, minimum: 0}
      flip: {type: boolean}
      threshold: {type: number, minimum: 0, maximum: 1}
      agreement_floor: {type: number, minimum: 0, exclusiveMaximum: 1}
      no_horizon_share: {type: number, exclusiveMinimum: 0, maximum: 1}
      confident: {type: [number, "null"], minimum: 0.5, exclusiveMaximum: 1, description: "network probability of confident sky (1 - it: ground) for a column to hold a skyline; null = 0.5 level"}
      min_run: {type: number, minimum: 0, maximum: 1}
      edge_cost: {type: number, description: "largest mean nodal cost of a path that keeps a thin sky's horizon and a side run's extent; negative = never"}
      evidence_nats: {type: [number, "null"], exclusiveMinimum: 0, description: "fine evidence only within this many nats of the network's best split; null = whole photo"}
      basin_nats: {type: [number, "null"], exclusiveMinimum: 0, description: "and within this many nats of the network's other local splits; null = the best split's band only"}
      intra_stage: {type: boolean, description: "the DP may walk up or down inside a column (thesis 4.4.2), following cliffs steeper than one row per column"}
      baseline: {type: string}
      failure_examples: {type: integer, minimum: 1}
      patches:
        type: object
        additionalProperties: false
        description: "the DCSI's patch CNN of the ctx method, trained on the real photos' key points (other settings: config cnn)"
        properties:
          epochs: {type: integer, minimum: 1}
          max_patches: {type: integer, minimum: 0, description: "0: every key point"}
          clahe_clip: {type: [number, "null"], exclusiveMinimum: 0, description: "the patch CNN is trained and run on the grey equalized by CLAHE with this clip limit; null = the plain grey"}
      train:
        type: object
        additionalProperties: false
        properties:
          work_width: {type: integer, minimum: 32}
          widths: {type: array, minItems: 5, maxItems: 5, items: {type: integer, minimum: 1}}
          crop: {type: array, minItems: 2, maxItems: 2, items: {type: integer, minimum: 32}}
          pure_share: {type: number, minimum: 0, maximum: 1}
          cloud_share: {type: number, minimum: 0, maximum: 1, description: "share of crops with clouds painted into their sky"}
          haze_share: {type: number, minimum: 0, maximum: 1, description: "share of crops with haze over the ground below the skyline"}
          scale_range: {type: array, minItems: 2, maxItems: 2, items: {type: number, exclusiveMinimum: 0}}
          batch_size: {type: integer, minimum: 1}
          steps: {type: integer, minimum: 1}
          learning_rate: {type: number, exclusiveMinimum: 0}
          weight_decay: {type: number, minimum: 0}
          precision: {enum: [float32, bfloat16], description: "forward pass of the training under CPU bfloat16 autocast (weights stay float32)"}
  # section: verify
  verify:
    type: object
    additionalProperties: false
    properties:
      train_dataset: {type: string}
      test_dataset:
        description: the CH1-role set of Table 4.7; a list takes the first available
        oneOf: [{type: string}, {type: array, minItems: 1, items: {type: string}}]
      method: {type: string, pattern: "^(svm|cnn)-(dcsi|mdcsi)(\\+(canny|msee|gr))?$"}
      good_error_px: {type: number, exclusiveMinimum: 0}
      priors: {enum: [empirical, equal]}
      covariance: {enum: [full, pooled]}
      threshold: {type: number, minimum: 0, maximum: 1}
      nohorizon_dataset: {type: string}
      nohorizon_method: {type: string, pattern: "^(svm|cnn)-(dcsi|mdcsi)(\\+(canny|msee|gr))?$"}
      nohorizon_reference: {type: string}
      partial_dataset: {type: string}
      partial_model: {enum: [svm, cnn]}
      window: {type: integer, minimum: 1, description: odd}
      rel_level: {type: number, minimum: 0, maximum: 1}
      min_contrast: {type: number, minimum: 0}
      snap: {enum: [peak, level]}
      found_min_overlap: {type: number, minimum: 0, maximum: 1}
      detect_methods:
        type: array
        uniqueItems: true
        items: {type: string, pattern: "^(svm|cnn)-(dcsi|mdcsi)(\\+(canny|msee|gr))?$"}
      figure_images: {type: integer, minimum: 1, maximum: 20}
  # section: segment
  segment:
    type: object
    additionalProperties: false
    properties:
      train_dataset: {type: string}
      test_datasets: {type: array, items: {type: string}}
      methods:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [dcsi, ale, fcn8s, fcn16s, fcn32s, segnet]}
      crossval:
        type: object
        additionalProperties: false
        description: chapter 6 on real photos by grouped cross-validation (skyline.segment.crossval)
        properties:
          datasets: {type: array, items: {type: string}}
          methods:
            type: array
            minItems: 1
            uniqueItems: true
            items: {enum: [dcsi, ale, fcn8s, fcn16s, fcn32s, segnet]}
          n_folds: {type: integer, minimum: 2}
          radius_m: {type: number, exclusiveMinimum: 0}
        required: [datasets, methods, n_folds, radius_m]
      postprocessing:
        type: object
        additionalProperties: false
        properties:
          min_object_ratio: {type: number, minimum: 0, maximum: 1}
          hole_connectivity: {enum: [4, 8]}
          object_connectivity: {enum: [4, 8]}
      dcsi:
        type: object
        additionalProperties: false
        properties:
          n_pos: {type: integer, minimum: 1}
          n_neg: {type: integer, minimum: 1}
          C: {type: number, exclusiveMinimum: 0}
          normalization: {enum: [global, minmax, zscore]}
          score_norm: {enum: [minmax, sigmoid]}
          delta: {type: integer, minimum: 1}
          link_weight: {type: number, minimum: 0}
      ale:
        type: object
        additionalProperties: false
        properties:
          work_width: {type: integer, minimum: 16}
          n_rectangles: {type: integer, minimum: 0}
          rect_max_frac: {type: number, exclusiveMinimum: 0, maximum: 1}
          samples_per_image: {type: integer, minimum: 2}
          n_trees: {type: integer, minimum: 1}
          max_depth: {type: integer, minimum: 1}
          delta: {type: integer, minimum: 1}
          link_weight: {type: number, minimum: 0}
          grad_weight: {type: number, minimum: 0}
      fcn:
        type: object
        additionalProperties: false
        properties:
          widths: {type: array, items: {type: integer, minimum: 1}, minItems: 5, maxItems: 5}
          head: {type: integer, minimum: 1}
          dropout: {type: number, minimum: 0, maximum: 0.95}
          epochs: {type: integer, minimum: 1}
          batch_size: {type: integer, minimum: 1}
          learning_rate: {type: number, exclusiveMinimum: 0}
          weight_decay: {type: number, minimum: 0}
          val_fraction: {type: number, minimum: 0, maximum: 0.9}
          work_width: {type: integer, minimum: 32}
      segnet:
        type: object
        additionalProperties: false
        properties:
          widths: {type: array, items: {type: integer, minimum: 1}, minItems: 1}
          convs: {type: array, items: {type: integer, minimum: 1}, minItems: 1}
          epochs: {type: integer, minimum: 1}
          batch_size: {type: integer, minimum: 1}
          learning_rate: {type: number, exclusiveMinimum: 0}
          weight_decay: {type: number, minimum: 0}
          val_fraction: {type: number, minimum: 0, maximum: 0.9}
          input_size: {type: array, items: {type: integer, minimum: 32}, minItems: 2, maxItems: 2}
      figure_examples: {type: integer, minimum: 1, maximum: 30}
  # section: geoloc
  geoloc:
    type: object
    additionalProperties: false
    properties:
      datasets: {type: array, items: {type: string}}
      model: {enum: [svm, cnn]}
      scores:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [dcsi, dcsi_contrast, dcsi_reaches, oracle]}
      contrast_px: {type: number, exclusiveMinimum: 0}
      oracle_sigma_px: {type: number, exclusiveMinimum: 0}
      reaches:
        type: object
        additionalProperties: false
        required: [max_distance_m, cap_px, polish_deg]
        properties:
          max_distance_m: {type: array, items: {type: number, exclusiveMinimum: 0}}
          cap_px: {type: number, exclusiveMinimum: 0}
          polish_deg:
            oneOf:
              - {type: "null"}
              - {type: array, items: {type: number, minimum: 0, maximum: 10}, minItems: 3, maxItems: 3}
      radius_m: {type: number, exclusiveMinimum: 0}
      max_distance_m: {type: number, exclusiveMinimum: 0}
      n_azimuths: {type: integer, minimum: 360, maximum: 100000}
      refraction: {type: number, minimum: 0, maximum: 1}
      interpolation: {enum: [bilinear, triangle]}
      resample: {type: boolean}
      window_deg:
        type: array
        items: {type: number, minimum: 0, maximum: 180}
        minItems: 3
        maxItems: 3
      pso:
        type: object
        additionalProperties: false
        properties:
          n_particles: {type: integer, minimum: 1}
          n_iterations: {type: integer, minimum: 0}
          inertia: {type: number, minimum: 0}
          cognitive: {type: number, minimum: 0}
          social: {type: number, minimum: 0}
          max_velocity: {type: number, exclusiveMinimum: 0}
          restarts: {type: integer, minimum: 1}
          sweep_step_deg: {type: number, minimum: 0}
          sweep_keep: {type: integer, minimum: 1}
          patience: {type: integer, minimum: 0}
          tol: {type: number, minimum: 0}
      ablation:
        type: object
        description: search variant name -> overrides of geoloc.pso
        additionalProperties:
          type: object
          additionalProperties: false
          properties:
            n_particles: {type: integer, minimum: 1}
            n_iterations: {type: integer, minimum: 0}
            max_velocity: {type: number, exclusiveMinimum: 0}
            restarts: {type: integer, minimum: 1}
            sweep_step_deg: {type: number, minimum: 0}
            sweep_keep: {type: integer, minimum: 1}
            patience: {type: integer, minimum: 0}
            tol: {type: number, minimum: 0}
      thresholds_deg: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
      figure_examples: {type: integer, minimum: 1, maximum: 20}
      failure_examples: {type: integer, minimum: 1, maximum: 20}
      real:
        type: object
        additionalProperties: false
        required: [datasets, dem_dir, radius_m, missing_tiles, min_distance_m, eye_height_m,
                   trim, distortion, reference_max_px, prior_sigma_deg, thresholds_deg, figure_examples,
                   cap_px, dcsi, focal_range]
        properties:
          datasets: {type: array, items: {type: string}}
          dem_dir: {type: string}
          radius_m: {type: number, exclusiveMinimum: 0, maximum: 500000}
          missing_tiles: {enum: [void, error]}
          min_distance_m: {type: number, minimum: 0}
          eye_height_m: {type: number, minimum: 0}
          trim: {type: number, minimum: 0, maximum: 0.9}
          distortion: {type: boolean}
          focal_range: {type: [number, "null"], minimum: 0, exclusiveMaximum: 0.5}
          cap_px: {type: [number, "null"], exclusiveMinimum: 0}
          dcsi: {type: boolean}
          reference_max_px: {type: number, exclusiveMinimum: 0}
          prior_sigma_deg:
            type: array
            items: {type: number, minimum: 0}
            minItems: 3
            maxItems: 3
          thresholds_deg: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
          figure_examples: {type: integer, minimum: 1, maximum: 20}
  locate:
    type: object
    additionalProperties: false
    required: [dem_dir, index, datasets, skylines, areas, shortlist, focal_range]
    properties:
      dem_dir: {type: string}
      index:
        type: object
        additionalProperties: false
        required: [spacing_m, reach_m, n_azimuths, eye_height_m, refraction]
        properties:
          spacing_m: {type: number, minimum: 10, maximum: 10000}
          reach_m: {type: number, minimum: 1000, maximum: 200000}
          n_azimuths: {type: integer, minimum: 8, maximum: 3600}
          eye_height_m: {type: number, minimum: 0}
          refraction: {type: number, minimum: 0, maximum: 1}
      datasets: {type: array, items: {type: string}}
      skylines: {type: array, items: {enum: [truth, detected]}, minItems: 1}
      areas:
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[a-z0-9_]+$"}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [radius_km, offset_km]
          properties:
            radius_km: {type: [number, "null"], exclusiveMinimum: 0, maximum: 100}
            offset_km: {type: number, minimum: 0}
      shortlist: {type: integer, minimum: 1, maximum: 1000}
      focal_range: {type: [number, "null"], minimum: 0, exclusiveMaximum: 0.5}
  report:
    type: object
    additionalProperties: false
    properties:
      title: {type: string}
      examples: {type: integer, minimum: 1, maximum: 20}
