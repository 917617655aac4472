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
