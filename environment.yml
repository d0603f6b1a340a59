# Conda environment equivalent to requirements.txt (which pins the exact versions used in CI).
name: wingaero
channels:
  - conda-forge
dependencies:
  - python=3.11
  - numpy
  - scipy
  - matplotlib
  - xarray
  - h5netcdf
  - h5py
  - pytest
  - hypothesis
  - nbclient
  - ipykernel
  - tqdm
  - pandas
  - pyyaml
  - pip
  - pip:
      - "jupyter-book>=1.0.4.post1,<2"
      - sphinx-mathjax-offline
      - sphinxcontrib-bibtex
      - -e .
