"""How fast does walk.py train? Measured against what a user would pick instead.

1. ms per SAC update: walk.py's `sac_update` against the plain eager update in
   `../shared/bench/sac_reference.py` (same sizes, same process, interleaved rounds, so
   the machine's noise hits both alike), reported as a ratio at each thread count. Where
   `../shared` is absent (a learner's checkout) the comparison is skipped, saying so,
   and walk.py is timed alone.
2. end-to-end env steps/s of walk.py's training loop (env, acting, updates; the final
   evaluation left out, as the peers have none) at the peers' hyperparameters, and,
   with `--peers-python`, Stable-Baselines3's and SBX's SAC on the same env in the same
   sitting (`../shared/bench/peer_sac.py`, run by that interpreter, which has them).

Every figure is printed with the CPU steal share of its stretch (/proc/stat): a number
taken while the hypervisor lent the cores elsewhere is slower than the code.

    python benchmarks/bench_train.py                   # defaults: hidden 256, batch 256
    python benchmarks/bench_train.py --rounds 5 --peers-python /tmp/peers/bin/python
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import torch

REPO = Path(__file__).resolve().parents[1]
REFERENCE = REPO.parent / "shared" / "bench" / "sac_reference.py"
PEERS = REPO.parent / "shared" / "bench" / "peer_sac.py"
sys.path.insert(0, str(REPO))

from common.run_output import cpu_ticks, steal_share  # noqa: E402


def load_module(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def walk_update_fn(walk, hidden: int, batch: int, buffer: int = 50_000):
    """walk.py's update on a random buffer of the same shape as the reference's."""
    cfg = walk.Config(hidden_dim=hidden, batch_size=batch)
    device = torch.device("cpu")
    learner = walk.Learner(23, 8, hidden, cfg.lr, cfg.alpha, cfg.autotune, device)
    buf = walk.ReplayBuffer(buffer, 23, 8, device, seed=0)
    buf.table[:] = torch.randn(buf.table.shape).numpy()
    buf.table[:, buf.cols[4]] = (torch.rand(buffer) < 0.01).float().numpy()
    buf.size = buffer
    return lambda: walk.sac_update(learner, buf.sample(batch), cfg.gamma, cfg.tau)


def seconds_per_call(fn, n: int, warmup: int = 30) -> float:
    for _ in range(warmup):
        fn()
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n


def steal_text(start, end) -> str:
    share = steal_share(start, end)
    return "steal n/a" if share is None else f"steal {share:.1%}"


def time_updates(walk, threads: int, a) -> None:
    torch.set_num_threads(threads)
    ours = walk_update_fn(walk, a.hidden, a.batch)
    ref = None
    if REFERENCE.exists():
        ref = (
            load_module("sac_reference", REFERENCE)
            .ReferenceSAC(hidden=a.hidden, batch=a.batch)
            .update
        )
    ours_t, ref_t = [], []
    start = cpu_ticks()
    for _ in range(a.rounds):
        ours_t.append(seconds_per_call(ours, a.updates))
        if ref:
            ref_t.append(seconds_per_call(ref, a.updates))
    steal = steal_text(start, cpu_ticks())
    o = statistics.median(ours_t) * 1e3
    rounds = ", ".join(f"{t * 1e3:.2f}" for t in ours_t)
    print(
        f"[{threads} thread{'s' if threads > 1 else ''}] walk.py update:   {o:6.2f} ms "
        f"(rounds: {rounds})"
    )
    if ref:
        r = statistics.median(ref_t) * 1e3
        rounds = ", ".join(f"{t * 1e3:.2f}" for t in ref_t)
        print(
            f"[{threads} thread{'s' if threads > 1 else ''}] reference update: "
            f"{r:6.2f} ms (rounds: {rounds})"
        )
        print(
            f"[{threads} thread{'s' if threads > 1 else ''}] ratio walk/reference: "
            f"{o / r:.2f}x  {steal}"
        )
    else:
        print(f"  {steal}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--hidden", type=int, default=256)
    p.add_argument("--batch", type=int, default=256)
    p.add_argument("--updates", type=int, default=200, help="updates per timing round")
    p.add_argument(
        "--rounds",
        type=int,
        default=3,
        help="interleaved rounds; the median is reported",
    )
    p.add_argument(
        "--threads",
        type=int,
        nargs="+",
        default=[1, 2],
        help="torch thread counts to time the update at",
    )
    p.add_argument(
        "--e2e_steps",
        type=int,
        default=6000,
        help="env steps of the end-to-end runs (0 skips them)",
    )
    p.add_argument(
        "--learning_starts",
        type=int,
        default=1000,
        help="warm-up steps of the end-to-end runs, as peer_sac.py's default",
    )
    p.add_argument(
        "--peers-python",
        dest="peers_python",
        default=None,
        help="a Python with stable-baselines3 and sbx-rl: times them end to end too",
    )
    a = p.parse_args()
    walk = load_module("walk", REPO / "chapters" / "ch2.5_walk" / "walk.py")
    print(f"torch {torch.__version__}, hidden {a.hidden}, batch {a.batch}")
    if not REFERENCE.exists():
        print(
            f"note: {REFERENCE} is absent (it ships with the course's shared tools, "
            "not with the repository): timing walk.py's update alone, no ratio"
        )
    for threads in a.threads:
        time_updates(walk, threads, a)

    if a.e2e_steps:
        end_to_end(walk, a)


def end_to_end(walk, a) -> None:
    """walk.py's loop at the peers' schedule (one gradient step per env step after the
    warm-up, no evaluation before the end), then each peer, one after the other."""
    loop_end = []
    real_finish = walk.TrainingRun.finish

    def finish(run):
        loop_end.append(time.perf_counter())
        return real_finish(run)

    walk.TrainingRun.finish = finish
    with tempfile.TemporaryDirectory() as out:
        cfg = walk.Config(
            total_steps=a.e2e_steps,
            learning_starts=a.learning_starts,
            eval_every=a.e2e_steps,
            out=out,
        )
        start, t0 = cpu_ticks(), time.perf_counter()
        record = walk.train(cfg)
        loop = loop_end[0] - t0
    updates = a.e2e_steps - a.learning_starts
    print(
        f"end-to-end walk.py ({record['machine']['torch_threads']} threads, its "
        f"default): {a.e2e_steps} env steps ({updates} updates) in {loop:.1f} s, "
        f"{a.e2e_steps / loop:.0f} env steps/s  {steal_text(start, cpu_ticks())}"
    )
    if a.peers_python is None:
        return
    if not PEERS.exists():
        print(f"note: {PEERS} is absent: no peers timed")
        return
    for peer in ("sb3", "sbx"):
        start = cpu_ticks()
        command = [a.peers_python, str(PEERS), "--repo", str(REPO)]
        command += ["--steps", str(a.e2e_steps), "--learning_starts"]
        command += [str(a.learning_starts), "--threads", "2", "--only", peer]
        done = subprocess.run(command, capture_output=True, text=True, check=True)
        print(f"end-to-end {done.stdout.strip()}  {steal_text(start, cpu_ticks())}")


if __name__ == "__main__":
    main()
