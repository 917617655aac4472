# The drift check on every push and pull request: the README's test command, then the
# strict check of the real course (a shown code region that changed since regions.lock
# pinned it fails here, with the region's diff printed under the error).
name: CI

on:
  push:
  pull_request:

permissions:
  contents: read

jobs:
  test:
    runs-on: ubuntu-latest
    # Debian with Python 3.11, as the README's commands assume: Debian's chromium is a
    # real package (Ubuntu's is a snap, which does not run in CI). Chromium needs a
    # larger /dev/shm than Docker's default.
    container:
      image: python:3.11-bookworm
      options: --shm-size=2g
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@v5
      - name: Cache pip's downloads
        uses: actions/cache@v5
        with:
          path: ~/.cache/pip
          key: pip-py3.11-${{ hashFiles('pyproject.toml') }}
          restore-keys: pip-py3.11-
      - name: Cache the browser runtimes (pinned in build_site/vendor.py)
        uses: actions/cache@v5
        with:
          path: .cache/vendor
          key: vendor-${{ hashFiles('build_site/vendor.py') }}
      - name: Install Debian's Chromium and Java
        run: >-
          apt-get update &&
          apt-get install -y chromium chromium-driver default-jre-headless
      - name: Install the course with its test extra
        run: python3.11 -m venv .venv && .venv/bin/pip install -e '.[test,ray]'
      - name: Test
        run: .venv/bin/python -m pytest -n auto --dist loadfile
      - name: Drift check
        run: .venv/bin/python -m build_site check --strict
