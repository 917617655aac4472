# Chapter 2.2's other seeds at the reference budget, beside the reference run:
# policies/ch2.2_sac/seeds/seed<S>.
# python tools/sweep.py sweeps/ch2.2_seeds.yaml   (format: docs/sweeps.md)
name: ch2.2_seeds
script: chapters/ch2.2_sac/sac.py
seeds: [1, 2]
set:
  device: cpu
out: policies/ch2.2_sac/seeds/seed{seed}
