#!/usr/bin/env bash
# Seeds fuzz/corpus/{parse,roundtrip,translate} from the shipped specs and the
# bench formulas, fuzz/corpus/onnx from the committed bundle's models, and
# fuzz/corpus/artifact from the specs compiled with target/release/hint2c.
set -euo pipefail
cd "$(dirname "$0")"
for t in parse roundtrip translate; do
  mkdir -p "corpus/$t"
  find ../specs -name '*.spec' -exec cp {} "corpus/$t/" \;
  n=0
  for f in ../tests/data/bench/formulas.ltl ../tests/data/bench/formulas.paren.ltl; do
    while IFS= read -r line; do
      n=$((n + 1))
      printf '%s' "$line" > "corpus/$t/bench-$n"
    done < "$f"
  done
done
mkdir -p corpus/onnx corpus/artifact
cp ../models/toy-squares/hi.onnx ../models/toy-squares/lo.onnx corpus/onnx/
if [ -x ../target/release/hint2c ]; then
  for spec in ../specs/*/*.spec; do
    env="$(dirname "$spec")/env.json"
    ../target/release/hint2c compile "$spec" --env "$env" \
      -o "corpus/artifact/$(basename "$(dirname "$spec")")-$(basename "$spec" .spec).json" 2>/dev/null || true
  done
fi
echo "seeded $(ls corpus/parse | wc -l) inputs per spec target, $(ls corpus/onnx | wc -l) models, $(ls corpus/artifact | wc -l) artifacts"
