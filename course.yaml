# The course: its title, what it teaches (the front page's description), where it is
# published, and its chapters in reading order.
# `repository` (<owner>/<name> on GitHub) turns on the "Open in Colab" button; null
# says "soon". .github/workflows/pages.yml pushes the site to `site_branch` (default
# gh-pages), where Colab opens the notebooks from.
title: zero2robot
description: >
  Robot learning from scratch, one working robot per chapter. Every number on a page is
  measured by the code the page shows, and every trained policy runs live in your browser.
repository: null
chapters:
  - ch2.2_sac
  - ch2.5_walk
  - ch2.7_randomize
