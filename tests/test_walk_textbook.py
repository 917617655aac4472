"""walk.py stays a program a learner can study (issue 23): public torch only, the shown
regions short and free of the chapter, the whole file the chapter's program and no
more. These guard the page's lesson the way the region lock guards its text."""

from __future__ import annotations

import ast

from walk_helpers import REPO, WALK

from build_site.regions import parse_regions
from common.diagnostics import Diagnostics

SAC_REGIONS = ("model", "replay", "update")


def regions() -> dict[str, str]:
    """walk.py's regions as the page shows them, by name."""
    diags = Diagnostics(REPO)
    found = parse_regions(WALK.read_text(encoding="utf-8"), WALK, "walk.py", diags)
    assert not diags.items
    return {key.partition("#")[2]: r.text for key, r in found.items() if "#" in key}


def test_walk_py_uses_no_private_or_internal_torch_api():
    tree = ast.parse(WALK.read_text(encoding="utf-8"))
    private = [
        f"line {node.lineno}: .{node.attr}"
        for node in ast.walk(tree)
        if isinstance(node, ast.Attribute)
        and node.attr.startswith("_")
        and not (node.attr.startswith("__") and node.attr.endswith("__"))
    ]
    internal = [
        f"line {node.lineno}: torch.ops"
        for node in ast.walk(tree)
        if isinstance(node, ast.Attribute)
        and node.attr == "ops"
        and isinstance(node.value, ast.Name)
        and node.value.id == "torch"
    ]
    assert private + internal == []


def test_the_learner_fits_on_a_few_pages_and_knows_nothing_of_the_chapter():
    shown = regions()
    lines = sum(len(shown[name].splitlines()) for name in SAC_REGIONS)
    assert lines <= 150, f"model + replay + update are {lines} lines"
    for name in SAC_REGIONS:
        for word in ("Quadruped", "cfg", "OBS_DIM", "ACT_DIM", "blind", "torso"):
            assert word not in shown[name], f"region {name} names {word}"


def test_each_loss_has_one_backward_and_one_public_optimizer_step():
    update = regions()["update"]
    assert update.count(".backward()") == 3  # critics, actor, temperature
    assert update.count("_opt.step()") == 3
    assert "F.mse_loss" in update and ".rsample()" in regions()["model"]


def test_the_train_loop_is_shown_and_short_and_the_file_is_the_program():
    train = regions()["train"]
    assert len(train.splitlines()) <= 60
    for step in ("env.step(", "buffer.add(", "sac_update(", "run.evaluate("):
        assert step in train
    assert len(WALK.read_text(encoding="utf-8").splitlines()) <= 550
