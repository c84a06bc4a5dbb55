"""Shared fixtures of the Python package's tests: the repository's paths and
the CLI binaries the package is checked against (built once per session)."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SPECS = ROOT / "specs"
TOY_ENV = SPECS / "toy-squares" / "env.json"
CALVIN_ENV = SPECS / "calvin" / "env.json"
TOY_BUNDLE = ROOT / "models" / "toy-squares"


def spec_files():
    """Every spec of specs/ with the env it is written against."""
    out = []
    for spec in sorted(SPECS.rglob("*.spec")):
        env = next(p / "env.json" for p in spec.parents if (p / "env.json").is_file())
        out.append((spec, env))
    return out


@pytest.fixture(scope="session")
def cli():
    """Paths of `hint2c` and `hint2` (a debug build of this checkout)."""
    subprocess.run(
        ["cargo", "build", "--quiet", "--locked", "--bin", "hint2c", "--bin", "hint2"],
        cwd=ROOT,
        check=True,
    )
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return {"hint2c": target / "debug" / "hint2c", "hint2": target / "debug" / "hint2"}


def run_cli(args, **kw):
    """Runs a CLI command from the repository root, colours off."""
    env = dict(os.environ, NO_COLOR="1")
    return subprocess.run(
        [str(a) for a in args], cwd=ROOT, capture_output=True, text=True, env=env, **kw
    )
