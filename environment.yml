# Conda environment with exactly the versions of requirements.txt (the lock compiled from pyproject.toml):
#   conda env create -f environment.yml
name: wingaero
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -r requirements.txt
      - -e .
