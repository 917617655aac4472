# Chapter 2.7, exercise 1: does training through shoves make the gait take a hard shove?
# python tools/sweep.py sweeps/ch2.7_ex1.yaml   (format: docs/sweeps.md)
name: ch2.7_ex1
script: chapters/ch2.7_randomize/randomize.py
seeds: [0, 1, 2]
set:
  total_steps: 15000
grid:
  shove_every: [0.0, 3.0]
