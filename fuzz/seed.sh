#!/usr/bin/env bash
# Seeds fuzz/corpus/{parse,roundtrip} from the shipped specs and the bench formulas.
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
echo "seeded $(ls corpus/parse | wc -l) inputs per target"
