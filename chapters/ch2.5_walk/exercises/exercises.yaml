# Chapter 2.5's exercises (format: docs/authoring.md). Numbers come from exercise_runs,
# the results/<id>.json files that the author's step, record.py, writes after a full run
# of its sweep; `minutes` is that sweep's wall clock, the time of the reader's `command`.
# The reader's `check` judges the runs their `command` wrote and writes nothing.
- id: ex1
  title: Does the gait emerge on every seed?
  question: |
    The reference run's mean held-out distance first clears half a metre at step
    {{ reference_run.emergence_step }}. Cut the budget to
    {{ exercise_runs.ex1.budget_steps }} env steps and train seeds 0, 1 and 2. Does every
    seed's final policy walk, on average over its {{ run.evaluation.final_episodes }}
    held-out starts (a mean forward distance beyond half a metre)? Predict, and write down
    why before you run it: one seed is an anecdote, and so is one episode.
  choices:
    - Yes, on all three seeds
    - On one or two of the three
    - "On none: that budget is too short"
  answer: |
    On this machine {{ exercise_runs.ex1.seeds_walking }} of the three seeds walk at that
    budget: seed 0's final policy averages
    {{ exercise_runs.ex1.arms.full[0].final.forward_distance.mean }} (it stays up in
    {{ exercise_runs.ex1.arms.full[0].final.stays_up }} of its starts), seed 1's
    {{ exercise_runs.ex1.arms.full[1].final.forward_distance.mean }}
    ({{ exercise_runs.ex1.arms.full[1].final.stays_up }}) and seed 2's
    {{ exercise_runs.ex1.arms.full[2].final.forward_distance.mean }}
    ({{ exercise_runs.ex1.arms.full[2].final.stays_up }}). Pooled over every start of every
    seed: {{ exercise_runs.ex1.pooled.full.forward_distance.mean }}, with
    {{ exercise_runs.ex1.pooled.full.stays_up }} of
    {{ exercise_runs.ex1.pooled.full.episodes }} episodes staying up. Walking early and
    staying up are different questions: report both, and the spread, not the best run.
  command: python tools/sweep.py sweeps/ex1.yaml
  minutes: exercise_runs.ex1.minutes
  check: pytest chapters/ch2.5_walk/exercises/checks.py -k ex1
- id: ex2
  title: What does hiding the velocity cost?
  question: |
    `--blind_velocity` zeroes the torso-velocity entries of the observation (20 to 22) for
    the agent. Train seeds 0, 1 and 2 with and without it at
    {{ exercise_runs.ex2.budget_steps }} env steps each. What happens to the held-out
    forward distance, over every start of every seed?
  choices:
    - Blind runs walk about as far as full-observation runs
    - Blind runs still walk, but clearly less far
    - Blind runs do not walk at all
  answer: |
    Full observation, pooled over the three seeds' starts:
    {{ exercise_runs.ex2.pooled.full.forward_distance.mean }} on average, with
    {{ exercise_runs.ex2.pooled.full.stays_up }} of
    {{ exercise_runs.ex2.pooled.full.episodes }} episodes staying up. Blind:
    {{ exercise_runs.ex2.pooled.blind_velocity.forward_distance.mean }}, with
    {{ exercise_runs.ex2.pooled.blind_velocity.stays_up }} of
    {{ exercise_runs.ex2.pooled.blind_velocity.episodes }}. The gap (full minus blind) is
    {{ exercise_runs.ex2.distance_gap.mean }}, with a 95% bootstrap interval from
    {{ exercise_runs.ex2.distance_gap.low }} to {{ exercise_runs.ex2.distance_gap.high }}
    over those episodes. The interval treats every start as independent; the three seeds
    are the real sample size, so read it as a trend, not a proof. The check asserts only
    that the full arm walks. The reward still pays for velocity, so the critic's targets
    carry it, but the policy must now infer its own speed from how its joints and posture
    change.
  command: python tools/sweep.py sweeps/ex2.yaml
  minutes: exercise_runs.ex2.minutes
  check: pytest chapters/ch2.5_walk/exercises/checks.py -k ex2
