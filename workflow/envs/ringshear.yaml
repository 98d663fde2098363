# The software of every rule: the project's pinned requirements.txt on Python 3.11.
# Without --software-deployment-method conda the rules run in the active
# environment (./run.sh and ./test.sh create .venv from requirements.txt).
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - pip
  - pip:
      - -r ../../requirements.txt
