# The same CI as the project's own: .ci/run builds the latest and the floor environments and runs
# python -m pytest in each (the floor needs Python 3.10; the latest runs on the newest set up here).
name: CI
on:
  push:
  pull_request:
  workflow_dispatch:
jobs:
  ci:
    runs-on: ubuntu-latest
    timeout-minutes: 45
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: |
            3.10
            3.11
      - name: .ci/run (latest and floor)
        run: bash .ci/run
        env:
          CI: "true"
