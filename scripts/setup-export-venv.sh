#!/usr/bin/env bash
# Makes third_party/export-venv (git-ignored) with the pinned PyTorch exporters of
# scripts/export-requirements.txt (torch 2.15.0, onnx 1.23.2, onnxscript 0.7.2,
# onnxruntime 1.32.0, numpy 2.4.6 and their dependency closure), for
# scripts/export_fixtures.py, plus scripts/train-requirements.txt (diffusers 0.43.0 and
# its closure) for scripts/train_calvin.py. Never needed by the test suite.
# torch's Linux wheel pulls the CUDA runtime packages: about 5.5 GB installed, a few
# minutes to install; torch runs on the CPU.
# Idempotent: when the venv already has exactly these pins it exits at once; when the
# pins changed it installs on top of the existing venv (--force: from scratch).
# Usage: bash scripts/setup-export-venv.sh [--force]
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$root/third_party/export-venv"
pins="$root/scripts/export-requirements.txt"
train_pins="$root/scripts/train-requirements.txt"
stamp="$venv/.setup-done"

for f in "$pins" "$train_pins"; do
    if [[ ! -f "$f" ]]; then
        echo "setup-export-venv: error: $f is missing" >&2
        exit 2
    fi
done
want="$(cat "$pins" "$train_pins")"
if [[ "${1:-}" != "--force" && -f "$stamp" ]] && [[ "$(cat "$stamp")" == "$want" ]] \
    && [[ -x "$venv/bin/python" ]]; then
    echo "setup-export-venv: third_party/export-venv is up to date"
    exit 0
fi

py="$(command -v python3 || command -v python || true)"
if [[ -z "$py" ]]; then
    echo "setup-export-venv: error: python3 (CPython 3.11, the version the pins are hashed for) is needed" >&2
    exit 2
fi
pyver="$("$py" -c 'import sys; print("%d.%d" % sys.version_info[:2])')"
if [[ "$pyver" != "3.11" ]]; then
    echo "setup-export-venv: error: $py is Python $pyver; the wheels in scripts/export-requirements.txt" \
        "are pinned by hash for CPython 3.11 on x86_64 Linux" >&2
    exit 2
fi

if [[ "${1:-}" == "--force" || ! -x "$venv/bin/python" ]]; then
    rm -rf "$venv"
    mkdir -p "$root/third_party"
    if ! "$py" -m venv "$venv"; then
        echo "setup-export-venv: error: '$py -m venv' failed; on Debian/Ubuntu install python3-venv" >&2
        exit 2
    fi
fi
rm -f "$stamp"
echo "setup-export-venv: installing the pinned exporters and diffusers into third_party/export-venv (about 5.5 GB)"
for f in "$pins" "$train_pins"; do
    if ! "$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
        --require-hashes -r "$f"; then
        echo "setup-export-venv: error: pip could not install ${f#"$root"/}" \
            "(needs PyPI access and about 6 GB of disk)" >&2
        exit 2
    fi
done
"$venv/bin/python" -c "import torch, onnx, onnxscript, onnxruntime, numpy, diffusers" || {
    echo "setup-export-venv: error: the exporters do not import in third_party/export-venv" >&2
    exit 2
}
printf '%s' "$want" > "$stamp"
echo "setup-export-venv: done"
