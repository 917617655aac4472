# Which run records the chapter reads, and what its prose claims about them. No number is
# copied here: the builder derives every value from the artifacts, and each claim is
# re-checked on every build.
artifacts: policies/ch2.2_sac
seed_runs: [run.json, seeds/seed1/run.json, seeds/seed2/run.json]
claims:
- id: the-hero-is-one-of-the-held-out-starts
  text: the hero episode is one of the held-out starts, replayed as the evaluation measured it
  expr: run.hero.seed == run.evaluation.hero_seed and any(s == run.hero.summary for s in run.final.per_start)
- id: the-hero-start-is-among-the-slowest-to-get-up
  text: almost every other start gets up sooner
  expr: run.hero.rank >= run.hero.of - 1
- id: nothing-terminates
  text: the pendulum cannot fall, so every episode runs to its time limit
  expr: >-
    run.final.stays_up == run.final.episodes
    and all(b.stays_up == b.episodes for b in [run.baselines.zero, run.baselines.random, run.baselines.swing_up])
- id: the-motor-cannot-hold-the-pole-level
  text: the motor cannot lift the pole straight up from hanging, or even hold it level
  expr: spec.motor_max_torque < spec.gravity_max_torque
- id: doing-nothing-never-balances
  text: neither zero nor random torque ever gets the pole up
  expr: run.baselines.zero.upright_time.max < 1 and run.baselines.random.upright_time.max < 1
- id: the-hand-controller-balances
  text: the hand-written swing-up balances from every held-out start
  expr: run.baselines.swing_up.upright_time.min > 5
- id: learned-balances-like-the-hand-controller
  text: the learned policy balances about as long as the hand-written swing-up, on average
  expr: >-
    abs(run.final.upright_time.mean - run.baselines.swing_up.upright_time.mean) < 0.5
    and abs(seeds_pooled.upright_time.mean - run.baselines.swing_up.upright_time.mean) < 0.5
- id: balances-within-budget
  text: every seed's mean held-out time upright passes five seconds well within its budget
  expr: all(s.emergence_step <= reference_run.total_steps / 2 for s in seeds)
- id: every-seed-balances
  text: every seed's final policy balances, on average over its held-out starts
  expr: len(seeds) == 3 and all(s.final.upright_time.mean > 5 for s in seeds)
- id: ex1-both-arms-balance-on-every-seed
  text: in the exercise, both the tuned and the fixed temperature balance on every seed
  expr: exercise_runs.ex1.seeds_balancing.tuned == 3 and exercise_runs.ex1.seeds_balancing.fixed == 3
- id: ex1-tuned-a-little-ahead
  text: pooled over every start of every seed, the tuned temperature balances a little longer than the fixed one
  expr: 0 < exercise_runs.ex1.upright_gap.mean < 1
- id: ex1-tuned-ahead-on-every-seed
  text: the tuned temperature is ahead on each of the three seeds
  expr: >-
    len(exercise_runs.ex1.arms.tuned) == 3
    and exercise_runs.ex1.arms.tuned[0].seed == exercise_runs.ex1.arms.fixed[0].seed
    and exercise_runs.ex1.arms.tuned[1].seed == exercise_runs.ex1.arms.fixed[1].seed
    and exercise_runs.ex1.arms.tuned[2].seed == exercise_runs.ex1.arms.fixed[2].seed
    and exercise_runs.ex1.arms.tuned[0].final.upright_time.mean > exercise_runs.ex1.arms.fixed[0].final.upright_time.mean
    and exercise_runs.ex1.arms.tuned[1].final.upright_time.mean > exercise_runs.ex1.arms.fixed[1].final.upright_time.mean
    and exercise_runs.ex1.arms.tuned[2].final.upright_time.mean > exercise_runs.ex1.arms.fixed[2].final.upright_time.mean
