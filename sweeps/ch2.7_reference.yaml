# Chapter 2.7's reference run: what policies/ch2.7_randomize/ holds and the page shows.
# python tools/sweep.py sweeps/ch2.7_reference.yaml   (format: docs/sweeps.md)
name: ch2.7_reference
script: chapters/ch2.7_randomize/randomize.py
seeds: [0]
set:
  device: cpu
out: policies/ch2.7_randomize
