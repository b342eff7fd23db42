channels:
  - conda-forge
dependencies:
  - python>=3.11
  - numpy
  - scipy
  - pandas
  - h5py
  - meshio
  - matplotlib
  - pyyaml
  - pip
  - pip:
      - -e ../..
