"""The hero player's speed and weight, measured in headless Chromium; with --old, the
player before the move to MuJoCo's own wasm build beside it, in one sitting.

    python benchmarks/bench_browser.py [--old] [--rounds 3] [--steps 5000] [--parity]

Builds a one-chapter test site (the real policies/ch2.5_walk artifacts when present,
re-recorded with the installed MuJoCo when the committed run is another version's; else
the test fixture actor), serves it on 127.0.0.1 with Python's plain static server (no
compression, no special headers) and prints:
- bytes the page loads before anyone presses anything (raw, and gzip -9 for a
  compressing host);
- bytes live play loads after pressing Live (raw and gzip -9);
- time from pressing Live to the first live frame, cold cache and warm cache;
- live control steps per second (physics substeps + observation + ONNX inference), with
  rendering off and with the SVG drawn after every step; also mj_step/s and
  session.run/s alone;
- the CPU steal share (/proc/stat) and load average over each measurement: a timing
  taken while the hypervisor or other jobs take the cores is slower than the code;
- per training snapshot (a v2 run's, as the browser tests pick it): bytes to show it and
  to run it live, and the time from choosing its curve point to its first frame.
With --old, the same page is also built by the code of OLD_COMMIT (Live on mujoco-js
0.0.7, MuJoCo 3.3.8, and onnxruntime-web 1.30.0; its runtimes fetched by that commit's
own vendor step into .cache/bench-old/, never into site/) and both are measured in
alternating order, round after round, then summarised side by side with new/old
ratios. With --parity, also where the browser and Python trajectories part and why
(docs/player.md). Goals from the issue: >= 1,000 control steps/s (20x real time), Live
-> first frame < 2 s warm, initial page < 300 KB.
"""

from __future__ import annotations

import argparse
import functools
import gzip
import http.server
import io
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from build_site import vendor  # noqa: E402
from common.envs.quadruped.config import MJCF_PATH  # noqa: E402
from common.envs.quadruped.rollout import load_rollout  # noqa: E402
from common.envs.quadruped.spec import env_spec  # noqa: E402
from common.run_output import cpu_ticks, steal_share  # noqa: E402
from tests.browser import fixtures, pages  # noqa: E402
from tests.browser.conftest import (  # noqa: E402
    CHROMIUM,
    CHROMIUM_ARGS,
    SNAP,
    hero_artifacts,
    real_artifacts,
    snapshot_run,
)

CHAPTER = "ch2.5_walk"
OLD_COMMIT = "5d036494d2fec60c3f4b79083b8f5721ecb02ebd"
"""The last commit whose Live ran mujoco-js@0.0.7 (MuJoCo 3.3.8) and
onnxruntime-web@1.30.0: --old builds the page with this commit's own player."""
OLD_ROOT = REPO / ".cache" / "bench-old"
"""Where --old keeps that commit's files and its runtimes (ignored by git)."""
OLD_BUILD = """
import sys
from pathlib import Path
from build_site import vendor
from common.envs.quadruped.config import MJCF_PATH
from common.envs.quadruped.rollout import load_rollout
from tests.browser import pages
art, site = Path(sys.argv[1]), Path(sys.argv[2])
vendor.ensure()
rollout = load_rollout(art / "hero_rollout.json")
pages.build_site(site, "ch2.5_walk", art, rollout, rollout["spec"], MJCF_PATH, True)
"""
"""Run inside OLD_COMMIT's tree: its vendor step, its player, the same artifacts."""


def make_site(root: Path) -> tuple[Path, str, dict, Path]:
    if real_artifacts():
        art, rollout, which = hero_artifacts(root / "artifacts")
    else:
        art = root / "artifacts"
        onnx = fixtures.make_actor_onnx(art / "walk_actor.onnx", **fixtures.WALKER)
        rollout, which = (
            fixtures.make_rollout(onnx, art / "hero_rollout.json"),
            "the test fixture actor (WALKER)",
        )
    site = root / "site"
    pages.build_site(
        site, CHAPTER, art, rollout, env_spec(), MJCF_PATH, builders_poster=True
    )
    return site, which, rollout, art


def old_tree() -> Path:
    """OLD_COMMIT's files, extracted once into OLD_ROOT (atomically: a whole tree or
    none)."""
    dest = OLD_ROOT / OLD_COMMIT
    if dest.is_dir():
        return dest
    archive = subprocess.run(
        ["git", "-C", str(REPO), "archive", "--format=tar", OLD_COMMIT],
        check=True,
        capture_output=True,
    ).stdout
    OLD_ROOT.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=OLD_ROOT, prefix=".partial-"))
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(tmp, filter="data")
    os.replace(tmp, dest)
    return dest


def make_old_site(artifacts: Path, site: Path) -> None:
    """The same chapter page built by OLD_COMMIT's code (its player, its runtimes)."""
    tree = old_tree()
    done = subprocess.run(
        [sys.executable, "-c", OLD_BUILD, str(artifacts), str(site)],
        cwd=tree,
        env={**os.environ, "PYTHONPATH": str(tree)},
        capture_output=True,
        text=True,
    )
    if done.returncode:
        raise SystemExit(
            f"building the old page in {tree} failed:\n{done.stderr[-3000:]}"
        )


class Handler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


def gz(data: bytes) -> int:
    return len(gzip.compress(data, 9))


class Traffic:
    """Bodies of every response a page received, from the moment `mark()` was last
    called."""

    def __init__(self, page):
        self.items: list[tuple[str, bytes]] = []
        page.on("response", self._on)

    def _on(self, response):
        try:
            body = response.body()
        except Exception:  # redirects and the like have no body
            body = b""
        if not response.url.startswith(("blob:", "data:")):  # not network traffic
            self.items.append((response.url, body))

    def take(self) -> list[tuple[str, bytes]]:
        out, self.items = self.items, []
        return out


def report_bytes(label: str, items) -> tuple[int, int]:
    raw = sum(len(b) for _, b in items)
    print(
        f"{label}: {raw:,} bytes raw, {sum(gz(b) for _, b in items):,} bytes gzip -9, "
        f"{len(items)} requests"
    )
    for url, body in sorted(items, key=lambda i: -len(i[1])):
        print(
            f"    {len(body):>12,}  {gz(body):>11,} gz  "
            f"{url.rsplit('/', 2)[-2]}/{url.rsplit('/', 1)[-1]}"
        )
    return raw, sum(gz(b) for _, b in items)


def press_live(page) -> float:
    t0 = time.perf_counter()
    page.click('[data-act="live"]')
    page.wait_for_function(
        "() => { const r = document.querySelector('.z2r-player');"
        " return r.dataset.mode === 'live' || r.dataset.liveError; }",
        timeout=120_000,
    )
    wall = time.perf_counter() - t0
    err = page.get_attribute(".z2r-player", "data-live-error")
    if err:
        raise SystemExit(f"live play failed: {err}")
    return wall


def first_over(err, bound: float):
    """The 1-based step at which a per-step error first exceeds `bound`, or None."""
    over = err > bound
    return int(over.argmax()) + 1 if over.any() else None


def parity_report(page, rollout: dict, onnx_path: Path) -> None:
    """Where browser and Python part: ONNX actions, open-loop physics, the closed loop,
    and how far a 1e-7 nudge to the actions carries in Python alone (how chaotic this
    policy's loop is)."""
    import numpy as np

    from common.envs.quadruped import QuadrupedEnv

    policy = fixtures.onnx_policy(onnx_path)
    env = QuadrupedEnv()
    obs = []
    for q, v in zip(rollout["qpos"], rollout["qvel"]):
        env.data.qpos[:], env.data.qvel[:] = q, v
        obs.append(env.observe())
    obs = np.array(obs)
    want = np.array([policy(o, 0) for o in obs])
    got = np.array(
        page.evaluate(
            """async (rows) => { const s = Z2RPlayer.players[0].sim, out = [];
        for (const r of rows) out.push(Array.from(await """
            """s.act(Float64Array.from(r)))); return out; }""",
            obs.tolist(),
        )
    )
    d = np.abs(got - want)
    print(
        f"ONNX on the rollout's {len(obs)} observations: max |browser - Python| "
        f"{d.max():.1e}; {int((d > 0).sum())} of {d.size} actions not bit-identical"
    )

    replay = np.array(
        page.evaluate(
            """(actions) => { const s = Z2RPlayer.players[0].sim; """
            """s.reset(s.policy.initial.seed);
        const q = []; for (const a of actions) { s.applyAndStep(a); """
            """q.push(Array.from(s.data.qpos)); if (s.done) break; }
        return q; }""",
            rollout["action"],
        )
    )
    err = np.abs(replay - np.array(rollout["qpos"][1 : len(replay) + 1])).max(axis=1)
    print(
        "open loop (Python's actions replayed in the browser), max |qpos| error "
        "up to step: "
        + ", ".join(
            f"{t} {err[:t].max():.1e}"
            for t in (10, 50, 100, 200, 300, 400, 500)
            if t <= len(err)
        )
        + f"; first step over 1e-12: {first_over(err, 1e-12)}"
    )

    live = page.evaluate(
        """async () => { const s = Z2RPlayer.players[0].sim; """
        """s.reset(s.policy.initial.seed);
        const xs = [], acts = [], obs = [];
        while (!s.done) { obs.push(Array.from(s.obs)); const a = await s.act(s.obs); """
        """acts.push(Array.from(a));
                          xs.push(s.applyAndStep(a).torsoX); }
        return {xs, acts, obs, x0: s.x0, fellAt: s.fellAt}; }"""
    )
    xs, base = np.array(live["xs"]), np.array(rollout["torso_x"])
    n = min(len(xs), rollout["steps"])
    xerr = np.abs(xs[:n] - base[1 : n + 1])
    aerr = np.abs(np.clip(live["acts"][:n], -1, 1) - np.array(rollout["action"][:n]))
    first_a, first_x = first_over(aerr.max(axis=1), 0.0), first_over(xerr, 1e-9)
    dist, rec = xs[-1] - live["x0"], base[-1] - base[0]
    print(
        "closed loop (policy in the loop, browser vs recorded): max |torso x| error "
        f"{xerr[:100].max():.1e} m over the first 100 steps, {xerr.max():.1e} m over "
        f"{n}; first action not bit-identical at step {first_a}, first torso x over "
        f"1e-9 m at step {first_x}"
    )
    print(
        f"  distance {dist:+.4f} m in {len(xs)} steps vs recorded {rec:+.4f} m in "
        f"{rollout['steps']} ({100 * (dist - rec) / rec:+.3f}%); fell at "
        f"{live['fellAt']} vs "
        f"{rollout['steps'] if rollout['summary']['terminated'] else None}"
    )
    seen64 = np.array(live["obs"][:n])
    seen32, want32 = seen64.astype(np.float32), obs[:n].astype(np.float32)
    first_o = first_over((seen32 != want32).any(axis=1).astype(float), 0.0)
    if first_a is not None:
        k = first_a - 1
        ulps = np.abs(seen32[k] - want32[k]) / np.spacing(np.abs(want32[k]))
        print(
            "  where they part: the float32 observations are identical for the first "
            f"{first_o - 1} steps; the observation after {k} steps (step {first_a}'s "
            f"input) differs from Python's by {np.abs(seen64[k] - obs[k]).max():.1e} "
            f"in float64, in {int((ulps > 0).sum())} float32 entries by at most "
            f"{ulps.max():.0f} ulp, which moves the actions by up to "
            f"{aerr[k].max():.1e}"
        )
        nudged = fixtures.distance_given_observation(rollout, policy, k, seen32[k])
        print(
            f"  Python alone, handed the browser's float32 observation after {k} "
            f"steps: distance {nudged:+.4f} m ({100 * (nudged - rec) / rec:+.3f}% from "
            "the recorded)"
        )

    for k in range(3):
        env, rng = QuadrupedEnv(), np.random.default_rng(k)
        o, px = env.reset(rollout["seed"]), [float(env.data.qpos[0])]
        for t in range(rollout["steps"]):
            o, _, term, _, info = env.step(policy(o, t) + rng.uniform(-1e-7, 1e-7, 8))
            px.append(info["torso_x"])
            if term:
                break
        px = np.array(px)
        m = min(len(px), 101)
        print(
            f"Python alone with +-1e-7 added to each action (run {k}): torso x differs "
            f"by {np.abs(px[:m] - base[:m]).max():.1e} m within 100 steps; distance "
            f"{px[-1] - px[0]:+.3f} m vs recorded {rec:+.3f} m ({len(px) - 1} steps)"
        )


def make_snapshot_site(site: Path) -> tuple[Path, str]:
    """The SNAP chapter of the browser tests (a v2 run with snapshots) into `site`."""
    run_dir = snapshot_run()
    rollout = load_rollout(run_dir / "hero_rollout.json")
    pages.build_site(
        site, SNAP, run_dir, rollout, rollout["spec"], MJCF_PATH, builders_poster=True
    )
    return run_dir, f"{SNAP}/index.html"


def _sizes(items) -> str:
    raw, packed = sum(len(b) for _, b in items), sum(gz(b) for _, b in items)
    return f"{raw:,} bytes raw, {packed:,} gzip -9"


def _choose(page, step: int) -> float:
    """Click the curve point of `step`; seconds until the player drew its first
    frame."""
    t0 = time.perf_counter()
    page.click(f'#training-curve-svg .tc-point[data-step="{step}"]')
    page.wait_for_function(
        "(step) => { const r = document.querySelector('.z2r-player');"
        " return r.dataset.policy === step && r.dataset.policyState === 'ready'; }",
        arg=str(step),
    )
    return time.perf_counter() - t0


def snapshot_report(browser, base_url: str, run_dir: Path) -> None:
    """Bytes each training snapshot costs to show and to run live, and the time from
    choosing its curve point to its first frame (the page's own clock, and wall time
    round the click)."""
    import json

    run = json.loads((run_dir / "run.json").read_text(encoding="utf-8"))
    ctx = browser.new_context(reduced_motion="reduce")
    page = ctx.new_page()
    traffic = Traffic(page)
    page.goto(f"{base_url}/{SNAP}/index.html", wait_until="networkidle")
    print(f"snapshots: {len(run['snapshots'])} from {run_dir}")
    report_bytes("  bytes before any interaction (snapshot page)", traffic.take())
    for snap in run["snapshots"]:
        wall = _choose(page, snap["step"])
        clock = page.get_attribute(".z2r-player", "data-policy-ready-ms")
        print(
            f"  step {snap['step']:,}: to show {_sizes(traffic.take())}; choose -> "
            f"first frame {1000 * wall:.0f} ms wall (page's clock {clock} ms)"
        )
    # Live for the last snapshot chosen loads the runtimes once; each other snapshot
    # then costs only its policy script.
    press_live(page)
    page.wait_for_load_state("networkidle")
    first = traffic.take()
    policy = [(u, b) for u, b in first if "/live/" in u and "-policy-" in u]
    print(
        f"  Live, first time (runtimes + env + this policy): {_sizes(first)}; "
        f"of which the policy {_sizes(policy)}"
    )
    for snap in run["snapshots"][:-1]:
        page.click('[data-act="recorded"]')
        _choose(page, snap["step"])
        traffic.take()
        wall = press_live(page)
        print(
            f"  Live for step {snap['step']:,} after that: {_sizes(traffic.take())}; "
            f"Live -> first live frame {1000 * wall:.0f} ms wall"
        )
    ctx.close()


STEPS_JS = """async (n) => {
    const pl = Z2RPlayer.players[0], s = pl.sim, mj = s.mj;
    const spec = s.spec, timed = async (render) => {
        let done = 0; const t0 = performance.now();
        while (done < n) { s.reset(s.policy.initial.seed); const before = s.t;
            await s.run(n - done, render ? () => pl.show(s.frame()) : null);
            done += s.t - before; }
        return n / ((performance.now() - t0) / 1000); };
    await timed(false);  // warm the JIT
    const off = await timed(false), on = await timed(true);
    s.reset(s.policy.initial.seed); let t0 = performance.now();
    for (let i = 0; i < 4 * n; i++) mj.mj_step(s.model, s.data);
    const mjs = 4 * n / ((performance.now() - t0) / 1000);
    t0 = performance.now();
    for (let i = 0; i < n; i++) await s.act(s.obs);
    const runs = n / ((performance.now() - t0) / 1000);
    return {off, on, mjs, runs, period: spec.control_period,
            substeps: spec.substeps}; }"""
"""Control steps/s with rendering off and on, then mj_step/s and session.run/s
alone."""


def pause(page) -> None:
    page.evaluate(
        "async () => { const p = Z2RPlayer.players[0]; p.pause(); await p.whenIdle(); }"
    )


def measure(browser, url: str, steps: int, warm_runs: int) -> dict:
    """One variant once, in a fresh browser context (an empty cache): Live cold, Live
    warm `warm_runs` times, the bytes Live fetched, then the live loop's speed. Leaves
    the cold page open in `result["page"]` (closed by the caller)."""
    start, load0 = cpu_ticks(), os.getloadavg()[0]
    ctx = browser.new_context(reduced_motion="reduce")
    page = ctx.new_page()
    traffic = Traffic(page)
    page.goto(url, wait_until="networkidle")
    before = traffic.take()
    cold = press_live(page)
    clock = page.get_attribute(".z2r-player", "data-live-ready-ms")
    page.wait_for_load_state("networkidle")
    live = traffic.take()
    warm = []
    for _ in range(warm_runs):
        page2 = ctx.new_page()
        page2.goto(url, wait_until="networkidle")
        warm.append(press_live(page2))
        page2.close()
    pause(page)
    speed = page.evaluate(STEPS_JS, steps)
    return {
        "ctx": ctx,
        "page": page,
        "before": before,
        "live": live,
        "cold": cold,
        "clock_ms": clock,
        "warm": warm,
        **speed,
        "steal": steal_share(start, cpu_ticks()),
        "load": max(load0, os.getloadavg()[0]),
    }


def _med(values) -> float:
    return statistics.median(values)


def summary(results: dict[str, list[dict]]) -> None:
    """Medians over the rounds per variant, side by side, and new/old where both
    ran."""
    rows = [
        ("Live -> first frame, cold (s)", lambda r: r["cold"], "{:.2f}"),
        ("Live -> first frame, warm best (s)", lambda r: min(r["warm"]), "{:.2f}"),
        ("Live -> first frame, warm median (s)", lambda r: _med(r["warm"]), "{:.2f}"),
        ("control steps/s, rendering off", lambda r: r["off"], "{:,.0f}"),
        ("control steps/s, SVG every step", lambda r: r["on"], "{:,.0f}"),
        ("mj_step/s alone", lambda r: r["mjs"], "{:,.0f}"),
        ("session.run/s alone", lambda r: r["runs"], "{:,.0f}"),
        ("CPU steal share (%)", lambda r: 100 * (r["steal"] or 0), "{:.1f}"),
        ("load average (max)", lambda r: r["load"], "{:.2f}"),
    ]
    names = list(results)
    rounds = len(results[names[0]])
    print(f"\nsummary: medians over {rounds} round(s) per variant")
    print(f"{'measure':40s}" + "".join(f"{n:>16s}" for n in names) + "   new/old")
    for label, get, fmt in rows:
        vals = [_med([get(r) for r in results[n]]) for n in names]
        machine = "steal" in label or "load" in label  # the machine's, not a ratio
        ratio = f"   {vals[0] / vals[1]:.2f}x" if len(vals) == 2 and not machine else ""
        print(f"{label:40s}" + "".join(f"{fmt.format(v):>16s}" for v in vals) + ratio)
    for n in names:
        per_round = ", ".join(
            f"cold {r['cold']:.2f} s / warm {min(r['warm']):.2f} s / "
            f"{r['off']:,.0f} steps/s (steal {100 * (r['steal'] or 0):.1f}%)"
            for r in results[n]
        )
        print(f"  {n} per round: {per_round}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument(
        "--steps", type=int, default=5000, help="control steps per timed live run"
    )
    p.add_argument(
        "--old",
        action="store_true",
        help=f"also measure the player of {OLD_COMMIT[:7]} (mujoco-js) in the same run",
    )
    p.add_argument(
        "--rounds", type=int, default=3, help="measurements per variant, alternating"
    )
    p.add_argument("--warm", type=int, default=3, help="warm-cache Lives per round")
    p.add_argument(
        "--parity",
        action="store_true",
        help="also print where browser and Python trajectories part",
    )
    p.add_argument(
        "--no-snapshots", action="store_true", help="skip the training-snapshot part"
    )
    args = p.parse_args(argv)
    if not CHROMIUM.exists():
        raise SystemExit(f"{CHROMIUM} not found")
    vendor.ensure()
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "www"
        site, which, rollout, art = make_site(Path(tmp))
        root.mkdir()
        os.replace(site, root / "new")
        variants = {"new": f"new/{CHAPTER}/index.html"}
        labels = {"new": f"{vendor.MUJOCO.key} + {vendor.ORT.key} (this tree)"}
        if args.old:
            make_old_site(art, root / "old")
            variants["old"] = f"old/{CHAPTER}/index.html"
            labels["old"] = (
                f"mujoco-js@0.0.7 + onnxruntime-web@1.30.0 ({OLD_COMMIT[:7]})"
            )
        snap_run, _ = make_snapshot_site(root / "new")
        httpd = http.server.ThreadingHTTPServer(
            ("127.0.0.1", 0), functools.partial(Handler, directory=str(root))
        )
        threading.Thread(target=httpd.serve_forever, daemon=True).start()
        base = f"http://127.0.0.1:{httpd.server_address[1]}"
        print(f"artifacts: {which}; pages under {base}/")
        for name, label in labels.items():
            print(f"  {name}: {label}")
        results: dict[str, list[dict]] = {name: [] for name in variants}
        with sync_playwright() as pw:
            browser = pw.chromium.launch(
                executable_path=str(CHROMIUM), args=CHROMIUM_ARGS
            )
            print(f"browser: Chromium {browser.version}; {os.cpu_count()} CPUs")
            for k in range(args.rounds):
                order = list(variants) if k % 2 == 0 else list(variants)[::-1]
                for name in order:
                    r = measure(
                        browser, f"{base}/{variants[name]}", args.steps, args.warm
                    )
                    if k == 0:
                        print(f"\n[{name}] {labels[name]}")
                        report_bytes("bytes before any interaction", r["before"])
                        report_bytes("bytes for live play (http)", r["live"])
                    if k == 0 and name == "new" and args.parity:
                        parity_report(r["page"], rollout, art / "walk_actor.onnx")
                    r["ctx"].close()
                    del r["ctx"], r["page"], r["before"], r["live"]
                    results[name].append(r)
            summary(results)
            if not args.no_snapshots:
                snapshot_report(browser, f"{base}/new", snap_run)
            browser.close()
        httpd.shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
