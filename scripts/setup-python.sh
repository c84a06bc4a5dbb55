#!/usr/bin/env bash
# Makes third_party/venv (git-ignored) with the pinned Python test oracles of
# scripts/python-requirements.txt (RTAMT for the STL robustness tests, onnxruntime and onnx for the ONNX tests,
# maturin and pytest for the Python package).
# Idempotent: when the venv already has exactly these pins it exits at once.
# Usage: bash scripts/setup-python.sh [--force]
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$root/third_party/venv"
pins="$root/scripts/python-requirements.txt"
stamp="$venv/.setup-done"

if [[ "${1:-}" != "--force" && -f "$stamp" ]] && cmp -s "$stamp" "$pins" \
    && [[ -x "$venv/bin/python" ]]; then
    echo "setup-python: third_party/venv is up to date"
    exit 0
fi

py="$(command -v python3 || command -v python || true)"
if [[ -z "$py" ]]; then
    echo "setup-python: error: python3 (3.8 or newer) is needed for the RTAMT oracle" >&2
    exit 2
fi

rm -rf "$venv"
mkdir -p "$root/third_party"
if ! "$py" -m venv "$venv"; then
    echo "setup-python: error: '$py -m venv' failed; on Debian/Ubuntu install python3-venv" >&2
    exit 2
fi
echo "setup-python: installing the pinned oracles into third_party/venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
    --require-hashes -r "$pins"
"$venv/bin/python" -c "import rtamt, onnxruntime, onnx, numpy, pytest" && "$venv/bin/maturin" --version >/dev/null || {
    echo "setup-python: error: the oracles do not import in third_party/venv" >&2
    exit 2
}
cp "$pins" "$stamp"
echo "setup-python: done"
