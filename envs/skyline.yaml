# Conda environment for `snakemake --sdm conda`; the same pins as requirements.txt.
name: skyline
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - pip
  - pip:
      - -r ../requirements.txt
      - -e ..
