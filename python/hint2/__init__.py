"""hint2 from Python: compile LTL/STL specs, track the automaton on your
robot's labels, and score or differentiate action chunks inside your own
guided sampler.

    import hint2
    art = hint2.compile("F (at_red & X F at_blue)", env="specs/toy-squares/env.json")
    J = art.score(art.initial, label_probs)            # label_probs: [K, N, L]
    J, dJ = art.score_grad(art.initial, label_probs)   # dJ: [K, N, L]

`hint2.torch` wraps `score` and `safety` as autograd functions (import it
when PyTorch is installed). docs/python.md is the guide.
"""

import os as _os
import warnings as _warnings

from . import _native
from ._native import (
    Artifact,
    ArtifactError,
    BundleError,
    Env,
    SpecError,
    Tracker,
    World,
)

# `Guide`: the guided controller of an exported model bundle (`hint2 bundle
# new`); `act(state, labels)` returns the next action, replanning every
# `exec_horizon` steps as `hint2 run` does. ONNX Runtime runs the models: its
# library is `HINT2_ORT_LIB`, else the `onnxruntime` package's when it is
# installed (found below, at import), else the one a source build of hint2
# was configured with (`scripts/setup-onnxruntime.sh`).

__all__ = [
    "Artifact",
    "ArtifactError",
    "BundleError",
    "Env",
    "Guide",
    "SpecError",
    "SpecWarning",
    "Tracker",
    "World",
    "compile",
]

__version__ = _native.VERSION


class SpecWarning(UserWarning):
    """A warning of the compiler about a spec (e.g. not stutter-invariant
    relative to the env, Definition 1); the text is the rendered diagnostic."""


def _is_path(spec):
    if isinstance(spec, _os.PathLike):
        return True
    if isinstance(spec, bytes):
        raise TypeError("spec: give str text or a path, not bytes")
    if not isinstance(spec, str):
        raise TypeError(f"spec: expected spec text or a path, got {type(spec).__name__}")
    # A one-line string naming an existing file, or ending in `.spec` (which no
    # formula does), is a path; anything else is text.
    one_line = "\n" not in spec and len(spec) < 4096
    return one_line and (spec.endswith(".spec") or _os.path.isfile(spec))


def compile(spec, env=None, gamma=_native.DEFAULT_GAMMA, strict=False,
            max_states=_native.DEFAULT_MAX_STATES, letters="auto"):
    """Compiles a spec to an `Artifact`.

    `spec`: the spec text, or the path of a spec file (an `os.PathLike`, or a
    one-line string naming an existing file or ending in `.spec`). `env`: the path of the env
    description (`hint2-env` JSON). `gamma`: the potentials' discount, in
    (0, 1]. `strict`: refuse a spec that is not stutter-invariant relative to
    the env instead of warning. `letters`: the alphabet the formula is
    translated over, as `hint2c compile --letters`: "all" (2^AP, then
    restricted to the env's Σ_M), "feasible" (Σ_M × 2^AP_lo from the start;
    with mutually exclusive labels, far fewer letters, and more than 16
    propositions), "auto" (feasible with an env past 5 propositions).

    The artifact is the one `hint2c compile` writes for the same inputs,
    byte for byte. A refused spec raises `SpecError` (its `str()` is the
    CLI's rendered diagnostic; `.code`, `.line`, `.column`); warnings are
    issued as `SpecWarning`.
    """
    if env is not None:
        env = _os.fspath(env)
    if _is_path(spec):
        art, warnings = _native.compile_file(_os.fspath(spec), env, gamma, strict, max_states,
                                             letters=letters)
    else:
        art, warnings = _native.compile_text(spec, env, gamma, strict, max_states,
                                             letters=letters)
    for w in warnings:
        _warnings.warn(w, SpecWarning, stacklevel=2)
    return art


def _find_onnxruntime():
    """Points `HINT2_ORT_LIB` at the ONNX Runtime library of the `onnxruntime`
    Python package when it is installed and nothing else is set (the runtime
    loads the library at run time)."""
    if _os.environ.get("HINT2_ORT_LIB"):
        return
    import importlib.util

    found = importlib.util.find_spec("onnxruntime")
    if found is None or not found.submodule_search_locations:
        return
    import glob

    for root in found.submodule_search_locations:
        libs = sorted(glob.glob(_os.path.join(root, "capi", "libonnxruntime.so.*")))
        if libs:
            _os.environ["HINT2_ORT_LIB"] = libs[-1]
            return


_find_onnxruntime()

Guide = _native.Guide
