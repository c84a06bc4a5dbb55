#!/usr/bin/env bash
# The first look at guided rollouts on calvin-ur5e with the committed bundle
# (models/calvin-ur5e): `F drawer_open`, `chained` and `region`, hint2 against
# the base policy (none) on the same resets, each from resets where the spec's
# behaviours can be done (--feasible, CALVIN-style matching start states) and,
# with RANDOM_RESETS=1, from any play reset; the base policy's behaviour distribution
# from resets; one guided decision's time split at K = 32.
# Writes JSON under OUT and prints a Markdown table (docs/calvin.md, "Results
# of guided rollouts"). Needs MuJoCo (scripts/setup-mujoco.sh).
# Usage: scripts/calvin_first_look.sh [EPISODES [OUT]]   (default 20, docs/results/calvin)
set -euo pipefail
cd "$(dirname "$0")/.."
episodes=${1:-20}
out=${2:-docs/results/calvin}
bash scripts/setup-mujoco.sh >/dev/null
bash scripts/setup-onnxruntime.sh >/dev/null
cargo build --release --locked -q --features mujoco --bin hint2 --bin hint2c
work=target/calvin-look
mkdir -p "$out" "$work"
bundle=models/calvin-ur5e
env=specs/calvin/env.json
for spec in single/drawer_open chained region cyclic; do
  target/release/hint2c compile "specs/calvin/$spec.spec" --env "$env" -o "$work/$(basename "$spec").json" 2>/dev/null
done
declare -A feasible=([drawer_open]=drawer_open [chained]=button_pressed,door_right,switch_off,drawer_close
                     [region]=switch_off)
for name in ${SPECS:-drawer_open chained region}; do
  for g in hint2 none; do
    echo "== $name, $g, $episodes episodes from seed 2000, resets with ${feasible[$name]} feasible"
    target/release/hint2 run --artifact "$work/$name.json" --bundle "$bundle" --episodes "$episodes" \
      --seed 2000 --guide "$g" --feasible "${feasible[$name]}" --out "$out/$name-$g.json" --quiet
    if [[ "${RANDOM_RESETS:-0}" == 1 ]]; then
      echo "== $name, $g, $episodes episodes from seed 2000, any play reset"
      target/release/hint2 run --artifact "$work/$name.json" --bundle "$bundle" --episodes "$episodes" \
        --seed 2000 --guide "$g" --out "$out/$name-random-$g.json" --quiet
    fi
  done
done
# What the unguided policy does from resets: a spec it never completes
# (two full cycles of `cyclic`), 720 steps, and the behaviours on the way.
echo "== base policy behaviours, 50 episodes of 720 steps from seed 3000"
target/release/hint2 run --artifact "$work/cyclic.json" --bundle "$bundle" --episodes 50 \
  --seed 3000 --guide none --max-steps 720 --out "$out/base-behaviours.json" --quiet
for name in chained region; do
  target/release/hint2 bench-guide --artifact "$work/$name.json" --bundle "$bundle" --decisions 60 \
    --json "$out/decision-$name.json" | tail -5
done
python3 - "$out" <<'PY'
import json, sys, collections
out = sys.argv[1]
import os
print("\n| spec | resets | guide | satisfied | 95% CI | violated | undecided | mean steps |")
print("|---|---|---|---:|---|---:|---:|---:|")
for name in ("drawer_open", "chained", "region"):
    for kind, suffix in (("feasible", ""), ("any", "-random")):
        for g in ("hint2", "none"):
            f = f"{out}/{name}{suffix}-{g}.json"
            if not os.path.exists(f):
                continue
            r = json.load(open(f))
            print(f"| {name} | {kind} | {g} | {r['satisfied']}/{r['episodes']} | {r['ci95'][0]:.2f}–{r['ci95'][1]:.2f} "
                  f"| {r['violated']} | {r['undecided']} | {r['mean_steps']:.0f} |")
r = json.load(open(f"{out}/base-behaviours.json"))
first, every = collections.Counter(), collections.Counter()
for e in r["per_episode"]:
    ev = e.get("events", [])
    if ev:
        first[ev[0]] += 1
    every.update(ev)
n = len(r["per_episode"])
print(f"\nbase policy, {n} episodes of {r['max_steps']} steps: behaviours completed (first one / all)")
print("| label | first | all |")
print("|---|---:|---:|")
for l in ["switch_on", "switch_off", "button_pressed", "drawer_open", "drawer_close", "door_left", "door_right"]:
    print(f"| {l} | {first[l]} | {every[l]} |")
print(f"| none completed | {n - sum(first.values())} | |")
PY
