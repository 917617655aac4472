# Chapter 2.2's reference run: what policies/ch2.2_sac/ will hold for the page.
# python tools/sweep.py sweeps/ch2.2_reference.yaml   (format: docs/sweeps.md)
name: ch2.2_reference
script: chapters/ch2.2_sac/sac.py
seeds: [0]
set:
  device: cpu
out: policies/ch2.2_sac
