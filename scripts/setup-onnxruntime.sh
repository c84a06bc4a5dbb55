#!/usr/bin/env bash
# Fetches the ONNX Runtime shared library that `hint2` loads at run time (forward
# passes of every model) from the pinned PyPI wheel (sha256 in
# scripts/onnxruntime-requirements.txt) into the git-ignored folder:
#   third_party/onnxruntime/lib/libonnxruntime.so.1.32.0, libonnxruntime_providers_shared.so, LICENSE
# hint2 finds it there (the path is baked in at build time by .cargo/config.toml);
# HINT2_ORT_LIB=/path/to/libonnxruntime.so overrides it.
# Idempotent: when the library is already in place it exits at once.
# Usage: bash scripts/setup-onnxruntime.sh [--force]
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dest="$root/third_party/onnxruntime"
pins="$root/scripts/onnxruntime-requirements.txt"
stamp="$dest/.setup-done"
lib="libonnxruntime.so.1.32.0"

if [[ "${1:-}" != "--force" && -f "$stamp" ]] && cmp -s "$stamp" "$pins" && [[ -f "$dest/lib/$lib" ]]; then
    echo "setup-onnxruntime: third_party/onnxruntime is up to date"
    exit 0
fi
py="$(command -v python3 || command -v python || true)"
[[ -n "$py" ]] || { echo "setup-onnxruntime: error: python3 with pip is needed to fetch the pinned wheel" >&2; exit 2; }

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
echo "setup-onnxruntime: downloading the pinned onnxruntime wheel from PyPI"
"$py" -m pip download --quiet --no-deps --only-binary=:all: --disable-pip-version-check \
    --python-version 3.11 --implementation cp --abi cp311 --platform manylinux_2_28_x86_64 \
    --require-hashes -r "$pins" -d "$tmp/wheels" \
    || { echo "setup-onnxruntime: error: pip could not fetch the pinned wheel" >&2; exit 2; }
rm -rf "$dest"
"$py" - "$tmp/wheels" "$dest" "$lib" <<'PY'
import glob, os, shutil, sys, zipfile
wheels, dest, lib = sys.argv[1:]
hits = glob.glob(os.path.join(wheels, "onnxruntime-1.32.0-*.whl"))
if len(hits) != 1:
    sys.exit(f"setup-onnxruntime: error: expected one onnxruntime wheel, found {hits}")
want = {f"onnxruntime/capi/{lib}": f"lib/{lib}",
        "onnxruntime/capi/libonnxruntime_providers_shared.so": "lib/libonnxruntime_providers_shared.so"}
with zipfile.ZipFile(hits[0]) as z:
    names = z.namelist()
    want["onnxruntime/LICENSE"] = "LICENSE"
    for member, rel in want.items():
        if member not in names:
            sys.exit(f"setup-onnxruntime: error: {member} missing from the wheel")
        os.makedirs(os.path.dirname(os.path.join(dest, rel)), exist_ok=True)
        with z.open(member) as src, open(os.path.join(dest, rel), "wb") as out:
            shutil.copyfileobj(src, out)
PY
cp "$pins" "$stamp"
echo "setup-onnxruntime: done: $(du -sh "$dest" | cut -f1) in third_party/onnxruntime"
