"""Install the newest wheel and the newest sdist of a folder each into a fresh venv and run the README's first
script there (`make check-dist`, docs/build.md "Wheels and the sdist").

    python scripts/check_dist.py target/wheels

The wheel must be tagged abi3 and manylinux 2.17 (manylinux2014) or older, so that it installs on any Linux with
glibc >= 2.17 and on any CPython >= 3.9. The sdist is built by pip in its own isolated environment (maturin from
the package index, the crate by cargo), as a user's `pip install gearoma-*.tar.gz` would; its cargo target folder
is kept in target/check-dist so a second run does not recompile the dependencies.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# The first ```python block of the README: the quick start a new user runs.
FIRST_SCRIPT = re.compile(r"```python\n(.*?)```", re.DOTALL)
# manylinux_2_17 or older (manylinux2014 = 2_17, manylinux2010 = 2_12, manylinux1 = 2_5).
WHEEL_TAG = re.compile(r"-cp39-abi3-(?:manylinux_2_(\d+)|manylinux(2014|2010|1))_x86_64")


def newest(folder: Path, pattern: str) -> Path:
    found = sorted(folder.glob(pattern), key=lambda p: p.stat().st_mtime)
    if not found:
        sys.exit(f"{folder}: no {pattern} (run `make wheel sdist`)")
    return found[-1]


def check_tag(wheel: Path) -> None:
    match = WHEEL_TAG.search(wheel.name)
    legacy = {"2014": 17, "2010": 12, "1": 5}
    if match is None or (int(match[1]) if match[1] else legacy[match[2]]) > 17:
        sys.exit(f"{wheel.name}: not an abi3 wheel for manylinux 2.17 or older")
    print(f"wheel tag: {wheel.name.split('-', 2)[2].removesuffix('.whl')}")


def install_and_run(artifact: Path, script: str, env_dir: Path) -> None:
    venv.create(env_dir, with_pip=True, clear=True)
    python = env_dir / "bin" / "python"
    env = dict(os.environ, CARGO_TARGET_DIR=str(ROOT / "target" / "check-dist"), MPLBACKEND="Agg")
    env.pop("VIRTUAL_ENV", None)
    print(f"== {artifact.name}: pip install into {env_dir}", flush=True)
    subprocess.run([python, "-m", "pip", "install", "-q", str(artifact)], check=True, env=env)
    print(f"== {artifact.name}: the README's first script", flush=True)
    # Run outside the source tree, so `import gearoma` finds the installed package, not python/gearoma.
    subprocess.run([python, "-c", script], check=True, env=env, cwd=env_dir.parent)


def main() -> None:
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "target" / "wheels"
    match = FIRST_SCRIPT.search((ROOT / "README.md").read_text())
    if match is None:
        sys.exit("README.md: no ```python block")
    wheel, sdist = newest(folder, "gearoma-*.whl"), newest(folder, "gearoma-*.tar.gz")
    check_tag(wheel)
    with tempfile.TemporaryDirectory(prefix="gearoma-check-dist-") as tmp:
        for label, artifact in (("wheel", wheel), ("sdist", sdist)):
            install_and_run(artifact, match[1], Path(tmp) / label)
    print("check-dist: the wheel and the sdist install and run the README's first script")


if __name__ == "__main__":
    main()
