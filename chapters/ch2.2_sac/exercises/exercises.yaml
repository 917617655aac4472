# Chapter 2.2's exercise (format: docs/authoring.md). Numbers come from exercise_runs,
# results/ex1.json, which record.py writes after a full run of its sweep.
- id: ex1
  title: What does tuning the temperature buy?
  question: |
    The temperature alpha sets the price of randomness, and by default SAC tunes it: it
    rises while the policy is less random than its target and falls while it is more.
    Hold it fixed instead at its starting value, 0.2, with `--no-autotune`, and train
    seeds 0, 1 and 2 both ways at {{ exercise_runs.ex1.budget_steps }} env steps each.
    Over every held-out start of every seed, how does the time upright compare?
  choices:
    - The fixed temperature balances clearly longer
    - About the same, with the tuned one a little ahead
    - The fixed temperature never learns to balance
  answer: |
    Tuned, pooled over the three seeds' starts:
    {{ exercise_runs.ex1.pooled.tuned.upright_time.mean }} upright on average; fixed:
    {{ exercise_runs.ex1.pooled.fixed.upright_time.mean }}. The gap (tuned minus fixed) is
    {{ exercise_runs.ex1.upright_gap.mean }}, with a 95% bootstrap interval from
    {{ exercise_runs.ex1.upright_gap.low }} to {{ exercise_runs.ex1.upright_gap.high }}
    over those episodes; the interval treats every start as independent, and the three
    seeds are the real sample size: the tuned temperature is ahead on each of them, and
    both arms balance on every one. A fixed alpha goes
    on paying for randomness the task stops needing once the pole is up; a tuned one is
    free to lower that price. On a task this small the difference is a fraction of a
    second, but the tuned temperature is one knob fewer to set by hand for every new
    robot.
  command: python tools/sweep.py sweeps/ch2.2_ex1.yaml
  minutes: exercise_runs.ex1.minutes
  check: pytest chapters/ch2.2_sac/exercises/checks.py -k ex1
