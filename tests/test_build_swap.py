"""The swap of a new site for the old says what happened when the old one cannot be
removed (chattr +i, simulated by a failing removal) or when Ctrl-C stops the removal,
and the next build removes what was left (issue 25)."""

from __future__ import annotations

from build_site import __main__ as cli
from build_site import write


def _half_remove_then(error):
    """A `_remove` that deletes one file of the old site, then fails like chattr +i."""
    real = write._remove

    def remove(folder):
        (folder / "index.html").unlink(missing_ok=True)
        raise error

    return real, remove


def test_a_swap_that_cannot_remove_the_old_site_says_so(course, monkeypatch, capsys):
    site = course / "site"
    assert write.build(course, site, strict=False).items == []
    real, remove = _half_remove_then(PermissionError(1, "Operation not permitted"))
    monkeypatch.setattr(write, "_remove", remove)
    assert cli.main(["build", "--root", str(course)]) == 1
    [old] = course.glob(".site.old-*")
    err = capsys.readouterr().err
    assert (
        "site:1: error[write]: the new site is in place, but the replaced one could "
        "not be removed (PermissionError: [Errno 1] Operation not permitted): "
        f"{old.name} is left, partly deleted; once it can be deleted (chattr -i, "
        "chmod -R u+w) the next build removes it"
    ) in err
    assert err.rstrip().endswith("build failed: 1 error(s), 0 warning(s)")
    assert "untouched" not in err and "nothing was written" not in err
    assert (site / write.MARKER).is_file() and (site / "index.html").is_file()
    monkeypatch.setattr(write, "_remove", real)
    assert cli.main(["build", "--root", str(course)]) == 0
    assert list(course.glob(".site.*")) == []


def test_ctrl_c_while_the_old_site_is_removed_says_the_new_one_is_in(
    course, monkeypatch, capsys
):
    site = course / "site"
    assert write.build(course, site, strict=False).items == []
    real, remove = _half_remove_then(KeyboardInterrupt())
    monkeypatch.setattr(write, "_remove", remove)
    assert cli.main(["build", "--root", str(course)]) == cli.INTERRUPTED
    [old] = course.glob(".site.old-*")
    assert capsys.readouterr().err == (
        f"build_site: interrupted; {old} left partly deleted: the new site is in "
        "place, and the next build removes what is left\n"
    )
    monkeypatch.setattr(write, "_remove", real)
    assert cli.main(["build", "--root", str(course)]) == 0
    assert list(course.glob(".site.*")) == []


def test_a_folder_named_like_an_old_site_but_without_the_marker_is_left_alone(
    course, tmp_path
):
    """The builder removes only folders that carry its marker (issue 38, B02): a
    user's `.site.old-notes` beside site/ survives the first build and every later
    one, beside the default site/ and beside any --site-dir."""
    notes = course / ".site.old-notes"
    notes.mkdir()
    (notes / "todo.md").write_text("draft\n", encoding="utf-8")
    elsewhere = tmp_path / "b"
    (elsewhere / ".site.old-backup").mkdir(parents=True)
    (elsewhere / ".site.old-backup" / "f").write_text("x\n", encoding="utf-8")
    for _ in range(2):
        assert cli.main(["build", "--root", str(course)]) == 0
        assert (
            cli.main(
                ["build", "--root", str(course), "--site-dir", str(elsewhere / "site")]
            )
            == 0
        )
    assert (notes / "todo.md").read_text(encoding="utf-8") == "draft\n"
    assert (elsewhere / ".site.old-backup" / "f").read_text(encoding="utf-8") == "x\n"
    assert (course / "site" / write.MARKER).is_file()
