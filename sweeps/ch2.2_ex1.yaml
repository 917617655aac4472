# Chapter 2.2, exercise 1: what does tuning the temperature buy over a fixed one?
# python tools/sweep.py sweeps/ch2.2_ex1.yaml   (format: docs/sweeps.md)
name: ch2.2_ex1
script: chapters/ch2.2_sac/sac.py
seeds: [0, 1, 2]
set:
  total_steps: 8000
  alpha: 0.2
grid:
  autotune: [true, false]
