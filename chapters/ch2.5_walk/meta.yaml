# Which run records the chapter reads, and what its prose claims about them. No number is
# copied here: the builder derives every value from the artifacts (build_site/derived.py),
# and each claim is re-checked on every build, so a run that changes a conclusion fails the
# build instead of shipping a false sentence.
artifacts: policies/ch2.5_walk
seed_runs: [run.json, seeds/seed1/run.json, seeds/seed2/run.json]
# The chapter's own figure, the mass x shove grid: its page side, beside the script
# that measures it (docs/authoring.md, "A figure of your own chapter").
figures: [robustness_page.py]
claims:
- id: hero-is-the-first-start
  text: the hero episode is the first held-out start, a rule fixed before training
  expr: run.hero.seed == run.evaluation.eval_seed and run.hero.summary == run.final.per_start[0]
- id: hero-is-neither-best-nor-worst
  text: by distance the hero episode is neither the best nor the worst of the held-out starts
  expr: 1 < run.hero.rank < run.hero.of
- id: walks-by-20k
  text: the reference run's mean held-out distance clears half a metre by 20,000 env steps
  expr: reference_run.emergence_step <= 20000
- id: outwalks-trot
  text: on average over the held-out starts, the learned gait travels further than the trot
  expr: run.final.forward_distance.mean > run.baselines.trot.forward_distance.mean
- id: trot-stays-up
  text: the scripted trot stays up from every held-out start
  expr: run.baselines.trot.stays_up == run.baselines.trot.episodes
- id: stand-stands
  text: standing still stays up from every start and barely moves
  expr: >-
    run.baselines.stand.stays_up == run.baselines.stand.episodes
    and abs(run.baselines.stand.forward_distance.mean) < 0.05
- id: random-does-not-walk
  text: uniform random actions do not walk
  expr: run.baselines.random.forward_distance.mean < 0.5
- id: every-seed-walks
  text: every seed's final policy walks, on average over its held-out starts
  expr: len(seeds) == 3 and all(s.walks for s in seeds)
- id: every-seed-outwalks-trot
  text: each seed's final policy goes further than the trot on average
  expr: >-
    all(s.final.forward_distance.mean > run.baselines.trot.forward_distance.mean
    for s in seeds)
- id: curve-has-falls
  text: on the way, some held-out evaluations have starts that end in a fall
  expr: training_curve.evals_with_falls > 0
- id: ex1-budget-after-emergence
  text: the exercise budget is past the step where the reference run first walks
  expr: reference_run.emergence_step <= exercise_runs.ex1.budget_steps
- id: reference-returns-within-a-few-percent
  text: on the reference seed the learned gait's and the trot's mean returns are within a few percent
  expr: >-
    abs(run.final.episode_return.mean - run.baselines.trot.episode_return.mean)
    < 0.05 * run.baselines.trot.episode_return.mean
- id: pooled-learned-earns-more
  text: pooled over the three seeds' starts, the learned gaits earn more return than the trot
  expr: seeds_pooled.episode_return.mean > run.baselines.trot.episode_return.mean
- id: learned-does-not-always-stay-up
  text: some held-out starts of the learned gait end in a fall; the trot's never do
  expr: >-
    0 < run.final.stays_up < run.final.episodes
    and run.baselines.trot.stays_up == run.baselines.trot.episodes
- id: every-full-learned-episode-beats-the-best-trot
  text: every learned episode that stays up earns more than the best trot episode
  expr: >-
    all(s.episode_return > max(t.episode_return for t in run.baselines.trot.per_start)
    for s in run.final.per_start if not s.terminated)
- id: seeds-1-and-2-earn-more-and-none-finishes-every-start
  text: seeds 1 and 2 out-earn the trot on average, and no seed finishes every start
  expr: >-
    seeds[1].final.episode_return.mean > run.baselines.trot.episode_return.mean
    and seeds[2].final.episode_return.mean > run.baselines.trot.episode_return.mean
    and all(s.final.stays_up < s.final.episodes for s in seeds)
    and seeds[1].final.episodes == seeds[2].final.episodes
- id: robustness-grid-layout
  text: the robustness grid's rows and columns are the ones the prose names
  expr: >-
    robustness.mass_scales[0] < 1 and robustness.mass_scales[1] == 1
    and robustness.mass_scales[3] > 1.5 and robustness.shove_scales[1] == 1
    and robustness.shove_scales[2] == 2
- id: every-seed-has-the-same-grid
  text: each seed's actor was measured on the reference grid, from as many starts
  expr: >-
    len(seeds) == 3 and seeds[0].run_record == 'run.json'
    and seeds[1].seed == 1 and seeds[2].seed == 2
    and all(s.robustness.mass_scales == robustness.mass_scales
    and s.robustness.shove_scales == robustness.shove_scales
    and s.robustness.seeds == robustness.seeds for s in seeds)
- id: trot-takes-the-button-shove
  text: on the nominal torso the trot stays up from every start after the button's shove
  expr: robustness.policies.trot[1][1].stays_up_frac == 1
- id: trot-falls-to-a-double-shove
  text: >-
    a shove twice the button's fells the trot from every start on the three lighter
    torsos and from most starts on the heaviest
  expr: >-
    robustness.policies.trot[0][2].stays_up_frac == 0
    and robustness.policies.trot[1][2].stays_up_frac == 0
    and robustness.policies.trot[2][2].stays_up_frac == 0
    and 0 < robustness.policies.trot[3][2].stays_up_frac < 0.5
- id: button-shove-two-seeds-less-steady-than-the-trot
  text: >-
    at the button's shove on the nominal torso two seeds' gaits stay up less often than
    the trot, and the third as often
  expr: >-
    len(s for s in seeds if s.robustness.policies.learned[1][1].stays_up_frac
    < robustness.policies.trot[1][1].stays_up_frac) == 2
    and all(s.robustness.policies.learned[1][1].stays_up_frac
    <= robustness.policies.trot[1][1].stays_up_frac for s in seeds)
- id: learned-sometimes-survives-hard-shoves
  text: on every seed the learned gait sometimes survives a shove twice the button's
  expr: >-
    all(any(row[2].stays_up_frac > 0 for row in s.robustness.policies.learned)
    for s in seeds)
- id: learned-less-steady-when-lighter
  text: >-
    unshoved, every seed's gait stays up less often on the lightest torso than on the
    heaviest
  expr: >-
    all(s.robustness.policies.learned[0][0].stays_up_frac
    < s.robustness.policies.learned[3][0].stays_up_frac for s in seeds)
