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
- id: hero-is-the-best-start
  text: by distance the hero episode is the best of the held-out starts
  expr: run.hero.rank == 1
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
- id: learned-earns-more-on-average
  text: on average over the held-out starts the learned gait earns more return than the trot
  expr: run.final.episode_return.mean > run.baselines.trot.episode_return.mean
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
- id: every-seed-earns-more-and-falls-somewhere
  text: every seed's final policy out-earns the trot on average, and none finishes every start
  expr: >-
    all(s.final.episode_return.mean > run.baselines.trot.episode_return.mean
    and s.final.stays_up < s.final.episodes for s in seeds)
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
  text: a shove twice the button's fells the trot from every start on every torso
  expr: all(row[2].stays_up_frac == 0 for row in robustness.policies.trot)
- id: button-shove-every-seed-less-steady-than-the-trot
  text: >-
    at the button's shove on the nominal torso every seed's gait stays up less often
    than the trot
  expr: >-
    all(s.robustness.policies.learned[1][1].stays_up_frac
    < robustness.policies.trot[1][1].stays_up_frac for s in seeds)
- id: learned-sometimes-survives-hard-shoves
  text: on every seed the learned gait sometimes survives a shove twice the button's
  expr: >-
    all(any(row[2].stays_up_frac > 0 for row in s.robustness.policies.learned)
    for s in seeds)
- id: learned-no-steadier-when-lighter
  text: >-
    unshoved, no seed's gait stays up more often on the lightest torso than on the
    heaviest, and two of the three stay up less often there
  expr: >-
    all(s.robustness.policies.learned[0][0].stays_up_frac
    <= s.robustness.policies.learned[3][0].stays_up_frac for s in seeds)
    and len(s for s in seeds if s.robustness.policies.learned[0][0].stays_up_frac
    < s.robustness.policies.learned[3][0].stays_up_frac) == 2
