# Which run records the chapter reads, and what its prose claims about them. No number is
# copied here: the builder derives every value from the artifacts (build_site/derived.py),
# and each claim is re-checked on every build.
artifacts: policies/ch2.7_randomize
seed_runs: [run.json, seeds/seed1/run.json, seeds/seed2/run.json]
# transfer.json (both arms on the test bodies and along each parameter) is drawn twice;
# the mass x shove grid is chapter 2.5's figure, its module shared, not copied.
figures: [transfer_page.py, curves_page.py, ../ch2.5_walk/robustness_page.py]
# Live can switch to chapter 2.5's actor on the same start, with the same body settings.
compare:
  artifacts: policies/ch2.5_walk
  label: chapter 2.5's gait
claims:
- id: hero-is-the-first-start
  text: the hero episode is the first held-out start, a rule fixed before training
  expr: run.hero.seed == run.evaluation.eval_seed and run.hero.summary == run.final.per_start[0]
- id: three-seeds-of-each-arm
  text: both arms hold the three training seeds, in order, each on the reference's starts
  expr: >-
    len(transfer.arms.after) == 3 and len(transfer.arms.before) == 3 and len(seeds) == 3
    and ((transfer.arms.after[0].seed == 0 and transfer.arms.before[0].seed == 0) and (transfer.arms.after[1].seed == 1 and transfer.arms.before[1].seed == 1) and (transfer.arms.after[2].seed == 2 and transfer.arms.before[2].seed == 2))
    and all(s.eval_seed == run.evaluation.eval_seed for s in transfer.arms.after)
    and all(s.eval_seed == run.evaluation.eval_seed for s in transfer.arms.before)
    and transfer.episodes == run.evaluation.final_episodes
- id: every-seed-walks
  text: every seed's randomized gait walks on the nominal body, on average over its starts
  expr: all(s.walks for s in seeds)
- id: test-bodies-outside-or-at-the-edge
  text: each test body lies outside its parameter's training range or at its edge
  expr: >-
    transfer.test_bodies.slippery.body.friction < run.args.friction_min
    and transfer.test_bodies.heavy.body.mass_scale > run.args.mass_max
    and transfer.test_bodies.weak.body.strength < run.args.strength_min
    and transfer.test_bodies.laggy.body.latency > run.args.latency_max
    and transfer.test_bodies.shoved.body.shove > run.args.shove_max
    and transfer.test_bodies.combined.body.latency == run.args.latency_max
    and transfer.test_bodies.combined.body.friction < run.args.friction_min
- id: before-heavier-does-not-fell-it
  text: chapter 2.5's gait stays up at least as often on a torso twice as heavy as on the nominal one, pooled
  expr: >-
    transfer.parameters.mass_scale[7] == 2
    and transfer.pooled.before.curves.mass_scale[7].stays_up >= transfer.pooled.before.test_bodies.nominal.stays_up
- id: before-floor-and-latency-fell-it
  text: chapter 2.5's gait stays up less often on the slippery floor and with one step of latency, pooled
  expr: >-
    transfer.pooled.before.test_bodies.slippery.stays_up < transfer.pooled.before.test_bodies.nominal.stays_up
    and transfer.parameters.latency[1] == 1
    and transfer.pooled.before.curves.latency[1].stays_up < transfer.pooled.before.test_bodies.nominal.stays_up
- id: before-stiffer-motors-fell-it
  text: stiffer motors fell chapter 2.5's gait more often, pooled
  expr: >-
    transfer.parameters.strength[7] > 1
    and transfer.pooled.before.curves.strength[7].stays_up < transfer.pooled.before.test_bodies.nominal.stays_up
- id: before-weak-motors-stand
  text: at the weakest motors every seed of chapter 2.5's gait stays up from every start and averages under half a metre
  expr: >-
    all(s.curves.strength[0].stays_up == s.curves.strength[0].episodes
    and s.curves.strength[0].forward_distance.mean < 0.5 for s in transfer.arms.before)
- id: after-steadier-and-slower-on-nominal
  text: on the nominal body the randomized gait stays up more often pooled and walks less far on every seed
  expr: >-
    transfer.pooled.after.test_bodies.nominal.stays_up > transfer.pooled.before.test_bodies.nominal.stays_up
    and ((transfer.arms.after[0].test_bodies.nominal.forward_distance.mean < transfer.arms.before[0].test_bodies.nominal.forward_distance.mean) and (transfer.arms.after[1].test_bodies.nominal.forward_distance.mean < transfer.arms.before[1].test_bodies.nominal.forward_distance.mean) and (transfer.arms.after[2].test_bodies.nominal.forward_distance.mean < transfer.arms.before[2].test_bodies.nominal.forward_distance.mean))
- id: after-slippery-and-latency-every-seed
  text: on the slippery floor and with the long latency the randomized gait stays up more often on every seed
  expr: >-
    ((transfer.arms.after[0].test_bodies.slippery.stays_up > transfer.arms.before[0].test_bodies.slippery.stays_up and transfer.arms.after[0].test_bodies.laggy.stays_up > transfer.arms.before[0].test_bodies.laggy.stays_up) and (transfer.arms.after[1].test_bodies.slippery.stays_up > transfer.arms.before[1].test_bodies.slippery.stays_up and transfer.arms.after[1].test_bodies.laggy.stays_up > transfer.arms.before[1].test_bodies.laggy.stays_up) and (transfer.arms.after[2].test_bodies.slippery.stays_up > transfer.arms.before[2].test_bodies.slippery.stays_up and transfer.arms.after[2].test_bodies.laggy.stays_up > transfer.arms.before[2].test_bodies.laggy.stays_up))
- id: after-heavy-and-combined-pooled-not-every-seed
  text: on the heavy torso and the combined body it stays up more often pooled, not on every seed; seed 1 is the exception on the combined body
  expr: >-
    transfer.pooled.after.test_bodies.heavy.stays_up > transfer.pooled.before.test_bodies.heavy.stays_up
    and transfer.pooled.after.test_bodies.combined.stays_up > transfer.pooled.before.test_bodies.combined.stays_up
    and transfer.arms.after[1].test_bodies.combined.stays_up < transfer.arms.before[1].test_bodies.combined.stays_up
    and transfer.arms.after[0].test_bodies.combined.stays_up > transfer.arms.before[0].test_bodies.combined.stays_up
    and transfer.arms.after[2].test_bodies.combined.stays_up > transfer.arms.before[2].test_bodies.combined.stays_up
- id: after-weak-motors-stand
  text: on weak motors every randomized seed stays up from every start and walks less far than chapter 2.5's of its seed
  expr: >-
    transfer.pooled.after.test_bodies.weak.stays_up == transfer.pooled.after.test_bodies.weak.episodes
    and ((transfer.arms.after[0].test_bodies.weak.forward_distance.mean < transfer.arms.before[0].test_bodies.weak.forward_distance.mean) and (transfer.arms.after[1].test_bodies.weak.forward_distance.mean < transfer.arms.before[1].test_bodies.weak.forward_distance.mean) and (transfer.arms.after[2].test_bodies.weak.forward_distance.mean < transfer.arms.before[2].test_bodies.weak.forward_distance.mean))
    and all(s.test_bodies.weak.forward_distance.mean > 0 for s in transfer.arms.before)
- id: after-hard-shove-not-helped
  text: after the hard shove the randomized gait stays up less often, pooled
  expr: >-
    transfer.pooled.after.test_bodies.shoved.stays_up < transfer.pooled.before.test_bodies.shoved.stays_up
    and transfer.test_bodies.shoved.body.shove == 2 * run.args.shove_max
- id: trot-still-takes-the-button-shove-best
  text: at the button's shove on the nominal torso the trot stays up at least as often as either learned gait, on every seed
  expr: >-
    all(s.robustness.policies.trot[1][1].stays_up_frac >= s.robustness.policies.learned[1][1].stays_up_frac
    and s.robustness.policies.trot[1][1].stays_up_frac >= s.robustness.policies.before[1][1].stays_up_frac
    for s in seeds)
    and robustness.mass_scales[1] == 1 and robustness.shove_scales[1] == 1
- id: map-splits-two-seeds-to-one
  text: at that cell the randomized gait stays up more often than chapter 2.5's on seeds 0 and 2, less on seed 1
  expr: >-
    seeds[0].robustness.policies.learned[1][1].stays_up_frac > seeds[0].robustness.policies.before[1][1].stays_up_frac
    and seeds[2].robustness.policies.learned[1][1].stays_up_frac > seeds[2].robustness.policies.before[1][1].stays_up_frac
    and seeds[1].robustness.policies.learned[1][1].stays_up_frac < seeds[1].robustness.policies.before[1][1].stays_up_frac
- id: ex1-hard-shove-fells-both
  text: at the exercise's budget the hard shove fells both arms from almost every start, and the gap's interval straddles zero
  expr: >-
    exercise_runs.ex1.shoved.shoves.stays_up_frac < 0.1
    and exercise_runs.ex1.shoved.no_shoves.stays_up_frac < 0.1
    and exercise_runs.ex1.shoved_up_gap.low < 0 < exercise_runs.ex1.shoved_up_gap.high
- id: ex1-arms-walk-alike
  text: on the nominal body the two exercise arms walk about as far, and neither stays up often
  expr: >-
    abs(exercise_runs.ex1.pooled.shoves.forward_distance.mean
    - exercise_runs.ex1.pooled.no_shoves.forward_distance.mean) < 0.1
    and exercise_runs.ex1.pooled.shoves.stays_up_frac < 0.25
    and exercise_runs.ex1.pooled.no_shoves.stays_up_frac < 0.25
