"""build_site.vendor: pinned runtimes, integrity-checked, the classic-script variants,
clear errors, and one MuJoCo version for Python and the browser."""

from __future__ import annotations

import functools
import http.server
import io
import json
import socket
import tarfile
import threading

import mujoco
import pytest

from build_site import vendor


def _tarball(files: dict[str, bytes]) -> bytes:
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz") as tar:
        for name, data in files.items():
            info = tarfile.TarInfo(f"package/{name}")
            info.size = len(data)
            tar.addfile(info, io.BytesIO(data))
    return buf.getvalue()


@pytest.fixture
def registry(tmp_path):
    """A 127.0.0.1 'registry' serving whatever tarballs the test puts under
    tmp_path/reg."""
    root = tmp_path / "reg"
    root.mkdir()

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *a):
            pass

    httpd = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(Quiet, directory=str(root))
    )
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    yield root, f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    httpd.server_close()


def test_a_tarball_that_fails_its_integrity_check_is_refused_and_nothing_is_written(
    registry, tmp_path
):
    root, url = registry
    v = vendor.MUJOCO.version
    # a scoped package's tarball is named without its scope
    (root / "@mujoco" / "mujoco" / "-").mkdir(parents=True)
    (root / "@mujoco" / "mujoco" / "-" / f"mujoco-{v}.tgz").write_bytes(
        _tarball(
            {
                "mujoco.js": b"var loadMujoco = 1; import.meta.url; "
                b"export default loadMujoco;",
                "mujoco.wasm": b"\0asm",
            }
        )
    )
    cache = tmp_path / "cache"
    with pytest.raises(
        vendor.VendorError, match=f"integrity check failed for @mujoco/mujoco@{v}"
    ):
        vendor.fetch(vendor.MUJOCO, cache, registry=url)
    assert not vendor.package_dir(vendor.MUJOCO, cache).exists()


def test_an_unreachable_registry_says_how_to_fix_it(tmp_path):
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(
        vendor.VendorError,
        match=r"cannot download .*/@mujoco/mujoco/-/mujoco-"
        + vendor.MUJOCO.version.replace(".", r"\.")
        + r"\.tgz.*python -m build_site\.vendor",
    ):
        vendor.fetch(
            vendor.MUJOCO, tmp_path / "cache", registry=f"http://127.0.0.1:{port}"
        )


def test_the_classic_wrapper_removes_the_module_syntax():
    out = vendor.mujoco_classic_script(
        "var loadMujoco = (() => 1)();\nvar u = import.meta.url;\nexport default "
        "loadMujoco;\n"
    )
    assert "import.meta" not in out and "export default" not in out
    assert "window.loadMujoco = loadMujoco;" in out and "var u = __z2rScriptUrl;" in out
    with pytest.raises(vendor.VendorError, match="no longer has the shape"):
        vendor.mujoco_classic_script(
            "export default loadMujoco; export default loadMujoco;"
        )


def test_the_wasm_file_script_carries_the_bytes_for_file_pages():
    out = vendor.mujoco_wasm_file_script(b"\0asm\1\0\0\0")
    assert out.splitlines()[-1] == 'window.Z2R_MUJOCO_WASM = "AGFzbQEAAAA=";'


def test_the_ort_script_file_carries_the_script_text_whole():
    """The worker of a reader's actor is built from this text on file:// pages
    (static/player-actor.js): quotes, backslashes and line breaks come back as they
    were."""
    text = 'var a = "x\\n";\n/* \u2028 */ ort = {};\n'
    out = vendor.ort_script_file(text.encode("utf-8")).splitlines()[-1]
    prefix = "window.Z2R_ORT_SCRIPT = "
    assert out.startswith(prefix) and out.endswith(";")
    assert json.loads(out[len(prefix) : -1]) == text


def test_python_and_the_browser_run_one_mujoco_version():
    """pyproject.toml's `mujoco==X` is the one place the version is written: the
    installed Python package and the fetched npm package must both be X."""
    assert vendor.MUJOCO.name == "@mujoco/mujoco"
    assert vendor.MUJOCO.version == vendor.mujoco_version() == mujoco.__version__, (
        f"Python runs mujoco {mujoco.__version__}, the browser "
        f"{vendor.MUJOCO.key}: reinstall (pip install -e .) after changing "
        "pyproject.toml"
    )


def test_a_mujoco_version_without_a_pinned_hash_names_both_files(tmp_path):
    pyproject = tmp_path / "pyproject.toml"
    pyproject.write_text(
        '[project]\ndependencies = ["numpy==2.4.6", "mujoco==0.0.1"]\n',
        encoding="utf-8",
    )
    assert vendor.mujoco_version(pyproject) == "0.0.1"
    with pytest.raises(
        vendor.VendorError,
        match=r"pyproject\.toml pins mujoco==0\.0\.1"
        r".*build_site/vendor\.py MUJOCO_INTEGRITY",
    ):
        vendor.mujoco_package(pyproject)
    pyproject.write_text('[project]\ndependencies = ["mujoco>=4"]\n', encoding="utf-8")
    with pytest.raises(vendor.VendorError, match="pin MuJoCo exactly once"):
        vendor.mujoco_version(pyproject)


def test_the_real_runtimes_are_cached_whole_and_copied(tmp_path):
    vendor.ensure()
    for pkg in vendor.PACKAGES:
        assert vendor.is_cached(pkg)
    classic = (vendor.package_dir(vendor.MUJOCO) / vendor.MUJOCO_CLASSIC).read_text(
        encoding="utf-8"
    )
    assert "import.meta" not in classic and "export default" not in classic
    written = vendor.copy_into(tmp_path / "assets")
    assert sorted(
        p.relative_to(tmp_path / "assets").as_posix() for p in written
    ) == sorted(rel for _, rel in vendor.shipped_files())
    for src, rel in vendor.shipped_files():
        assert (tmp_path / "assets" / rel).stat().st_size == src.stat().st_size
