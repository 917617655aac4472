# Publish the site on every push to the default branch: build it strictly, upload
# site/ as the Pages artifact, deploy it. Enable it once in the repository's settings:
# Settings -> Pages -> Source: GitHub Actions.
name: Pages

on:
  push:
  workflow_dispatch:

permissions:
  contents: read

# One deployment at a time: a newer push waits for the running one, never cuts it off.
concurrency:
  group: pages
  cancel-in-progress: false

jobs:
  build:
    if: github.ref_name == github.event.repository.default_branch
    runs-on: ubuntu-latest
    container:
      image: python:3.11-bookworm
    permissions:
      contents: write  # to push site/ to the site branch, where Colab finds notebooks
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
      - name: Install the course
        run: python3.11 -m venv .venv && .venv/bin/pip install -e .
      - name: Build the site
        run: .venv/bin/python -m build_site build --strict
      # Colab opens a notebook only from a branch of the repository: course.yaml's
      # site_branch (default gh-pages) gets the built site too.
      - name: Push site/ to the site branch
        env:
          GITHUB_TOKEN: ${{ secrets.GITHUB_TOKEN }}
          GIT_AUTHOR_NAME: github-actions[bot]
          GIT_AUTHOR_EMAIL: github-actions[bot]@users.noreply.github.com
          GIT_COMMITTER_NAME: github-actions[bot]
          GIT_COMMITTER_EMAIL: github-actions[bot]@users.noreply.github.com
          DEFAULT_BRANCH: ${{ github.event.repository.default_branch }}
        run: |
          branch="$(.venv/bin/python -c "import yaml
          print(yaml.safe_load(open('course.yaml')).get('site_branch') or 'gh-pages')")"
          # build --strict has refused a bad site_branch; this refuses the one
          # default branch the builder cannot know: the push would replace its history.
          if [ "$branch" = "$DEFAULT_BRANCH" ]; then
            echo "course.yaml: error[schema]: site_branch $branch is the default branch" >&2
            exit 1
          fi
          remote="https://x-access-token:${GITHUB_TOKEN}@${GITHUB_SERVER_URL#https://}"
          cd site
          git init -q -b "$branch"
          git add -A
          git commit -q -m "Site built from $GITHUB_SHA"
          git push -q -f "$remote/$GITHUB_REPOSITORY.git" "HEAD:$branch"
          rm -rf .git
      - uses: actions/upload-pages-artifact@v4
        with:
          path: site

  deploy:
    needs: build
    runs-on: ubuntu-latest
    permissions:
      pages: write
      id-token: write
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      - id: deployment
        uses: actions/deploy-pages@v5
