# Chapter 2.7's exercise (format: docs/authoring.md). Numbers come from exercise_runs,
# results/ex1.json, which record.py writes after a full run of its sweep; `minutes` is
# that sweep's wall clock, the time of the reader's `command`.
- id: ex1
  title: Do training's shoves buy a gait that takes a hard shove?
  question: |
    Train randomize.py at {{ exercise_runs.ex1.budget_steps }} env steps on seeds 0, 1
    and 2, twice: with the chapter's shoves during training (`--shove_every 3`) and with
    none (`--shove_every 0`), every other parameter randomized as the chapter does. Then
    play each final policy from its held-out starts on the hard-shove test body: one
    backwards shove at twice the player's strength, twice the hardest that training
    ever gave. Over every start of every seed, how do the two arms compare in how many
    starts stay up?
  choices:
    - The arm trained with shoves stays up clearly more often
    - About the same; a shove twice as hard as any in training fells both
    - The arm trained without shoves stays up more often
  answer: |
    On this machine, over the three seeds' {{ exercise_runs.ex1.shoved.shoves.episodes }}
    starts, the arm trained with shoves stays up after the hard shove in
    {{ exercise_runs.ex1.shoved.shoves.stays_up }} and the arm trained without them in
    {{ exercise_runs.ex1.shoved.no_shoves.stays_up }}: the gap in the share that stays up
    (shoves minus none) is {{ exercise_runs.ex1.shoved_up_gap.mean }}, with a 95%
    bootstrap interval from {{ exercise_runs.ex1.shoved_up_gap.low }} to
    {{ exercise_runs.ex1.shoved_up_gap.high }}, which straddles zero. A shove twice the
    hardest one training gave fells both, from almost every start. On the nominal body
    the two arms walk about as far ({{ exercise_runs.ex1.pooled.shoves.forward_distance.mean }}
    with shoves, {{ exercise_runs.ex1.pooled.no_shoves.forward_distance.mean }} without),
    and at this short budget neither stays up often even unshoved
    ({{ exercise_runs.ex1.pooled.shoves.stays_up }} and
    {{ exercise_runs.ex1.pooled.no_shoves.stays_up }} of
    {{ exercise_runs.ex1.pooled.shoves.episodes }}). Randomization buys robustness inside
    the ranges it draws from, and a little past them; a test body far outside them is a
    new body again. The interval treats every start as independent; the three seeds are
    the real sample size.
  command: python tools/sweep.py sweeps/ch2.7_ex1.yaml
  minutes: exercise_runs.ex1.minutes
  check: pytest chapters/ch2.7_randomize/exercises/checks.py -k ex1
