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
          enum: [synthetic, thesis-gt, sky-mask, csv, geopose3k]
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
  synth: {type: object}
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
    type: object
    additionalProperties: false
    properties:
      title: {type: string}
      examples: {type: integer, minimum: 1, maximum: 20}
