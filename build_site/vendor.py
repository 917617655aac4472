"""The browser runtimes, fetched from the npm registry at pinned versions and
integrity-checked.

No third-party file is committed: `python -m build_site.vendor` downloads each package's
tarball by name and version, checks its sha512 against the pin below (the registry's own
`dist.integrity`), and extracts only the files live play needs into
`.cache/vendor/<name>@<version>/`. Next to them it generates the classic-script variants
that pages opened from `file://` need (Chromium blocks ES modules and `fetch` there):

- `mujoco.classic.js`: MuJoCo's own single-threaded ES module (`@mujoco/mujoco`, the
  package's default export; the threaded `./mt` build would need cross-origin
  isolation), rewritten to assign `window.loadMujoco` instead of `export default`, and
  to read its own URL from `document.currentScript` instead of `import.meta.url`. Works
  over http too, so it is the only MuJoCo script the site ships; over http it fetches
  the stock `mujoco.wasm` (streaming compilation, Chromium's code cache).
- `mujoco-wasm-file.js`: `mujoco.wasm` as base64 in a classic script that assigns
  `window.Z2R_MUJOCO_WASM`, for `file://`, where the player hands the bytes to MuJoCo's
  loader as its `wasmBinary` option.
- `ort-wasm-file.js`: onnxruntime-web's wasm loader (`.mjs` text) and wasm bytes
  (base64) as one classic script that assigns `window.Z2R_ORT_FILE`; the player hands
  them to onnxruntime as a `blob:` URL and `ort.env.wasm.wasmBinary`. Over http the
  stock files are used instead (smaller: no base64).
- `ort-script-file.js`: onnxruntime-web's own script (`ort.wasm.min.js`) as text in a
  classic script that assigns `window.Z2R_ORT_SCRIPT`, for `file://`, where a worker
  cannot load a script by URL: the player builds the worker that runs a reader's actor
  from this text (static/player-actor.js). Over http the page fetches the stock file.

The MuJoCo version is written once, in pyproject.toml (`mujoco==X`): the browser's
`@mujoco/mujoco` is fetched at the same version, so Python and the page run one MuJoCo.

`copy_into(assets_dir)` puts the shipped files under `<assets_dir>/vendor/`.

    python -m build_site.vendor            # fetch into .cache/vendor/ (no-op when
                                           # cached)
    python -m build_site.vendor --list     # print the shipped files and their sizes
"""

from __future__ import annotations

import argparse
import base64
import hashlib
import io
import json
import os
import shutil
import sys
import tarfile
import tomllib
import urllib.error
import urllib.request
from dataclasses import dataclass
from pathlib import Path

from common.atomic import atomic_write_bytes, atomic_write_text

REPO_ROOT = Path(__file__).resolve().parents[1]
CACHE_ROOT = REPO_ROOT / ".cache" / "vendor"
DEFAULT_REGISTRY = "https://registry.npmjs.org"
REGISTRY_ENV = "npm_config_registry"
"""The environment variable npm itself reads for a mirror; honoured here for the same
reason."""
MARKER = ".complete"
"""Written last into a package's cache folder, holding its integrity string: present
means whole."""
FETCH_TIMEOUT_S = 60


class VendorError(RuntimeError):
    """A runtime could not be fetched, failed its integrity check, or is not what was
    expected."""


@dataclass(frozen=True)
class Package:
    """One npm package at a pinned version, and the files of its tarball that the site
    needs."""

    name: str
    version: str
    integrity: str
    """npm's `dist.integrity`: `sha512-` + base64 of the tarball's SHA-512."""
    files: tuple[str, ...]
    """Paths inside the tarball's `package/` folder to extract."""

    @property
    def key(self) -> str:
        return f"{self.name}@{self.version}"

    def tarball_url(self, registry: str) -> str:
        # a scoped package's tarball is named without its scope:
        # @mujoco/mujoco -> @mujoco/mujoco/-/mujoco-4.1.0.tgz
        base = self.name.rsplit("/", 1)[-1]
        return f"{registry.rstrip('/')}/{self.name}/-/{base}-{self.version}.tgz"


PYPROJECT = REPO_ROOT / "pyproject.toml"
MUJOCO_NPM = "@mujoco/mujoco"
MUJOCO_INTEGRITY = {
    "4.1.0": (
        "sha512-o24tXKVpfg/cxTam0mw5jijh8X76yz3HFaCWmrgdV+e1/7+Fd/09HD6QXlLssF0YHSg8JlEhcfUDDwjg5k3ZZA=="
    ),
}
"""npm's `dist.integrity` of `@mujoco/mujoco` per MuJoCo version: a new version in
pyproject.toml needs its hash here (`npm view @mujoco/mujoco@<version> dist.integrity`)
before anything is fetched."""


def mujoco_version(pyproject: Path = PYPROJECT) -> str:
    """The one MuJoCo version of the project: pyproject.toml's `mujoco==X` pin, which
    the Python side installs and the browser's `@mujoco/mujoco` is fetched at."""
    deps = tomllib.loads(pyproject.read_text(encoding="utf-8"))["project"][
        "dependencies"
    ]
    pins = [d.split("==", 1)[1].strip() for d in deps if d.startswith("mujoco==")]
    if len(pins) != 1:
        raise VendorError(
            f"{pyproject}: [project] dependencies must pin MuJoCo exactly once as "
            f"`mujoco==X` (the browser runs the same version), found {len(pins)}"
        )
    return pins[0]


def mujoco_package(pyproject: Path = PYPROJECT) -> Package:
    """`@mujoco/mujoco` at pyproject.toml's MuJoCo version, with its pinned hash."""
    version = mujoco_version(pyproject)
    if version not in MUJOCO_INTEGRITY:
        raise VendorError(
            f"{pyproject} pins mujoco=={version}, but build_site/vendor.py "
            f"MUJOCO_INTEGRITY has no hash for {MUJOCO_NPM}@{version}: add `npm view "
            f"{MUJOCO_NPM}@{version} dist.integrity` there"
        )
    return Package(
        name=MUJOCO_NPM,
        version=version,
        integrity=MUJOCO_INTEGRITY[version],
        # the package root is the single-threaded build (no cross-origin isolation)
        files=("mujoco.js", "mujoco.wasm"),
    )


MUJOCO = mujoco_package()
ORT = Package(
    name="onnxruntime-web",
    version="1.31.1",
    integrity="sha512-5GeH+bWQ+HxM10z7erGlsWqryrwMbSvm/1tkIsKTT48g0fI19VXVVC435t4t7VsPdSQeS7NmuZPXrQ73k82URw==",
    # The wasm-only build: ort.min.js would pull a 28 MB wasm with WebGPU/WebNN support.
    files=(
        "dist/ort.wasm.min.js",
        "dist/ort-wasm-simd-threaded.mjs",
        "dist/ort-wasm-simd-threaded.wasm",
    ),
)
PACKAGES = (MUJOCO, ORT)

MUJOCO_CLASSIC = "mujoco.classic.js"
MUJOCO_WASM = "mujoco.wasm"
MUJOCO_WASM_FILE = "mujoco-wasm-file.js"
ORT_FILE_SCRIPT = "ort-wasm-file.js"
ORT_SCRIPT_FILE = "ort-script-file.js"

SHIPPED = {
    MUJOCO.key: (MUJOCO_CLASSIC, MUJOCO_WASM, MUJOCO_WASM_FILE),
    ORT.key: (
        "ort.wasm.min.js",
        "ort-wasm-simd-threaded.mjs",
        "ort-wasm-simd-threaded.wasm",
        ORT_FILE_SCRIPT,
        ORT_SCRIPT_FILE,
    ),
}
"""Per package, the files (flat names in its cache folder) copied into the site."""


def sri_sha512(data: bytes) -> str:
    return "sha512-" + base64.b64encode(hashlib.sha512(data).digest()).decode("ascii")


def _download(url: str) -> bytes:
    try:
        with urllib.request.urlopen(url, timeout=FETCH_TIMEOUT_S) as r:
            return r.read()
    except (urllib.error.URLError, OSError) as e:
        reason = getattr(e, "reason", e)
        raise VendorError(
            f"cannot download {url}: {reason}. The browser runtimes come from the npm "
            "registry at set-up; "
            "run `python -m build_site.vendor` where the registry is reachable (or "
            f"set {REGISTRY_ENV} to a "
            f"mirror, or copy a filled .cache/vendor/ folder here)"
        ) from e


def _extract(pkg: Package, tarball: bytes) -> dict[str, bytes]:
    wanted = {f"package/{f}": f for f in pkg.files}
    out: dict[str, bytes] = {}
    with tarfile.open(fileobj=io.BytesIO(tarball), mode="r:gz") as tar:
        for member in tar.getmembers():
            if member.name in wanted and member.isfile():
                out[wanted[member.name]] = tar.extractfile(member).read()
    missing = sorted(set(pkg.files) - set(out))
    if missing:
        raise VendorError(f"{pkg.key}: tarball lacks {', '.join(missing)}")
    return out


def mujoco_classic_script(module_text: str) -> str:
    """MuJoCo's ES module as a classic script that sets `window.loadMujoco`.

    Only two constructs make it a module: `export default loadMujoco;` and
    `import.meta.url` (its own URL: Node's `createRequire`, and the base the wasm is
    found from when no `locateFile` is given; the player passes `locateFile` over http
    and `wasmBinary` from file://)."""
    export = "export default loadMujoco;"
    if module_text.count(export) != 1 or "import.meta.url" not in module_text:
        raise VendorError(
            f"{MUJOCO.key}: mujoco.js no longer has the shape this wrapper expects "
            f"(one `{export}` and `import.meta.url`); update build_site/vendor.py"
        )
    body = module_text.replace(export, "window.loadMujoco = loadMujoco;").replace(
        "import.meta.url", "__z2rScriptUrl"
    )
    return (
        f"// Generated by build_site/vendor.py from {MUJOCO.key} mujoco.js "
        "(Apache-2.0):\n"
        "// the ES module wrapped as a classic script so it also loads from file://.\n"
        "(function () {\n"
        "var __z2rScriptUrl = (document.currentScript && document.currentScript.src) "
        "|| location.href;\n"
        f"{body}\n}})();\n"
    )


def mujoco_wasm_file_script(wasm: bytes) -> str:
    """MuJoCo's wasm bytes as a classic script, for file:// pages (they cannot fetch
    a `.wasm`; the player hands the bytes to the loader as `wasmBinary`)."""
    return (
        f"// Generated by build_site/vendor.py from {MUJOCO.key} mujoco.wasm "
        "(Apache-2.0):\n"
        "// the wasm bytes inside a classic script, because file:// pages cannot "
        "fetch them.\n"
        f'window.Z2R_MUJOCO_WASM = "{base64.b64encode(wasm).decode("ascii")}";\n'
    )


def ort_file_script(loader_mjs: bytes, wasm: bytes) -> str:
    """onnxruntime-web's wasm loader and wasm bytes as a classic script, for file://
    pages."""
    return (
        f"// Generated by build_site/vendor.py from {ORT.key} (MIT): the wasm loader "
        "and\n"
        "// wasm bytes inside a classic script, because file:// pages cannot fetch or "
        "import them.\n"
        f"window.Z2R_ORT_FILE = {{mjs: {json.dumps(loader_mjs.decode('utf-8'))}, "
        f'wasm: "{base64.b64encode(wasm).decode("ascii")}"}};\n'
    )


def ort_script_file(script: bytes) -> str:
    """onnxruntime-web's script as text inside a classic script, for file:// pages (a
    worker built from it runs a reader's actor; workers there cannot load a URL)."""
    return (
        f"// Generated by build_site/vendor.py from {ORT.key} ort.wasm.min.js (MIT):\n"
        "// its text, for the worker a file:// page builds from it.\n"
        f"window.Z2R_ORT_SCRIPT = {json.dumps(script.decode('utf-8'))};\n"
    )


def _generate(pkg: Package, files: dict[str, bytes]) -> dict[str, bytes]:
    """The flat files stored in the cache for `pkg`: extracted ones plus generated
    variants."""
    flat = {Path(p).name: data for p, data in files.items()}
    if pkg is MUJOCO:
        flat[MUJOCO_CLASSIC] = mujoco_classic_script(
            flat["mujoco.js"].decode("utf-8")
        ).encode("utf-8")
        flat[MUJOCO_WASM_FILE] = mujoco_wasm_file_script(flat[MUJOCO_WASM]).encode(
            "utf-8"
        )
    elif pkg is ORT:
        flat[ORT_FILE_SCRIPT] = ort_file_script(
            flat["ort-wasm-simd-threaded.mjs"], flat["ort-wasm-simd-threaded.wasm"]
        ).encode("utf-8")
        flat[ORT_SCRIPT_FILE] = ort_script_file(flat["ort.wasm.min.js"]).encode("utf-8")
    return flat


def package_dir(pkg: Package, cache_root: Path | None = None) -> Path:
    """`pkg`'s folder in `cache_root` (default: CACHE_ROOT, read at call time)."""
    return (cache_root or CACHE_ROOT) / pkg.key


def is_cached(pkg: Package, cache_root: Path | None = None) -> bool:
    d = package_dir(pkg, cache_root)
    marker = d / MARKER
    stored = SHIPPED.get(pkg.key, tuple(Path(f).name for f in pkg.files))
    return (
        marker.is_file()
        and marker.read_text(encoding="utf-8").strip() == pkg.integrity
        and all((d / f).is_file() for f in stored)
    )


def fetch(
    pkg: Package, cache_root: Path | None = None, registry: str | None = None
) -> Path:
    """Make `pkg`'s cache folder whole (download, verify, extract, generate); return
    it."""
    d = package_dir(pkg, cache_root)
    if is_cached(pkg, cache_root):
        return d
    registry = registry or os.environ.get(REGISTRY_ENV) or DEFAULT_REGISTRY
    url = pkg.tarball_url(registry)
    tarball = _download(url)
    got = sri_sha512(tarball)
    if got != pkg.integrity:
        raise VendorError(
            f"integrity check failed for {pkg.key} from {url}: expected "
            f"{pkg.integrity}, "
            f"got {got}. Refusing to use it; nothing was written"
        )
    flat = _generate(pkg, _extract(pkg, tarball))
    (d / MARKER).unlink(missing_ok=True)
    for name, data in flat.items():
        atomic_write_bytes(d / name, data)
    atomic_write_text(d / MARKER, pkg.integrity + "\n")
    return d


def ensure(
    cache_root: Path | None = None, registry: str | None = None
) -> dict[str, Path]:
    """Every package cached; `{package key: cache folder}`."""
    return {pkg.key: fetch(pkg, cache_root, registry) for pkg in PACKAGES}


def shipped_files(cache_root: Path | None = None) -> list[tuple[Path, str]]:
    """(cached file, path relative to `site/assets/`) for every runtime file the site
    ships."""
    return [
        (package_dir(pkg, cache_root) / name, f"vendor/{pkg.key}/{name}")
        for pkg in PACKAGES
        for name in SHIPPED[pkg.key]
    ]


def copy_into(
    assets_dir: Path, cache_root: Path | None = None, registry: str | None = None
) -> list[Path]:
    """Copy the shipped runtime files into `<assets_dir>/vendor/` (fetching first if
    needed)."""
    ensure(cache_root, registry)
    written = []
    for src, rel in shipped_files(cache_root):
        dest = Path(assets_dir) / rel
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, dest)
        written.append(dest)
    return written


def main(argv=None) -> int:
    p = argparse.ArgumentParser(
        description="Fetch the pinned browser runtimes into .cache/vendor/."
    )
    p.add_argument(
        "--list", action="store_true", help="print the shipped files and their sizes"
    )
    args = p.parse_args(argv)
    try:
        ensure()
    except VendorError as e:
        print(f"error[vendor]: {e}", file=sys.stderr)
        return 1
    for src, rel in shipped_files():
        if args.list:
            print(f"{src.stat().st_size:>12,d}  {rel}")
    if not args.list:
        print(
            f"browser runtimes ready in {CACHE_ROOT}: "
            f"{', '.join(p.key for p in PACKAGES)}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
