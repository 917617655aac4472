# Chapter 2.7's other seeds at the reference budget: policies/ch2.7_randomize/seeds/
# seed<S>, which the chapter's meta.yaml (seed_runs) reads beside the reference run.
# python tools/sweep.py sweeps/ch2.7_seeds.yaml   (format: docs/sweeps.md)
name: ch2.7_seeds
script: chapters/ch2.7_randomize/randomize.py
seeds: [1, 2]
set:
  device: cpu
out: policies/ch2.7_randomize/seeds/seed{seed}
