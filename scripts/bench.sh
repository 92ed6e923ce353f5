#!/usr/bin/env bash
# `tsl bench` and the same work in PyTorch (scripts/bench_torch.py), run in one go on this
# machine: RUNS runs of each (default 5), interleaved, and one table of the medians and ratios.
# The spatial FK row is timed against pytorch-kinematics on the same URDF (robots/panda.urdf).
# PyTorch comes from the venv made by
#   python3 -m venv .venv-bench && .venv-bench/bin/pip install -r scripts/requirements-bench.txt
# DEVICE picks the tsl backend (default flex); TSL_THREADS the threads of a tsl cVAE or TSL step
# (default 2: the batch in two halves on forked graphs); THREADS the PyTorch threads (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${RUNS:-5}
device=${DEVICE:-flex}
python=${PYTHON:-.venv-bench/bin/python}
if ! "$python" -c "import torch" 2>/dev/null; then
  echo "bench.sh: no PyTorch at $python; install it with:" >&2
  echo "  python3 -m venv .venv-bench && .venv-bench/bin/pip install -r scripts/requirements-bench.txt" >&2
  exit 1
fi
cargo build --release -q
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for i in $(seq "$runs"); do
  ./target/release/tsl bench --device "$device" --threads "${TSL_THREADS:-2}" --json >> "$out/tsl.jsonl"
  "$python" scripts/bench_torch.py --threads "${THREADS:-2}" >> "$out/torch.jsonl"
  echo "run $i of $runs done" >&2
done
python3 - "$out/tsl.jsonl" "$out/torch.jsonl" <<'PY'
import json, statistics, sys
tsl = [json.loads(l) for l in open(sys.argv[1])]
torch = [json.loads(l) for l in open(sys.argv[2])]
med = lambda rows, k: statistics.median(r[k] for r in rows)
print(f"| work | tsl ({tsl[0]['device']}, {tsl[0]['threads']} threads) | {torch[0]['device']} | tsl / torch |")
print("|---|---|---|---|")
for key, name, unit in [("cvae_step_ms", "cVAE step, batch 4096", "ms"),
                        ("tsl_step_ms", "TSL step (decoder + FK), batch 4096", "ms"),
                        ("infer64_us", "decoder inference, batch 64", "us"),
                        ("ppo_update_ms", "PPO update of one 8192-step rollout", "ms"),
                        ("spatial_fk_ms", "spatial FK fwd+bwd, Panda, batch 4096", "ms")]:
    a, b = med(tsl, key), med(torch, key)
    print(f"| {name} | {a:.2f} {unit} | {b:.2f} {unit} | {a / b:.2f}x |")
print(f"\nmedians of {len(tsl)} runs each; tsl PPO on Tennis: {med(tsl, 'ppo_tennis_env_steps_per_s'):.0f} env steps/s")
ours, theirs = tsl[0]["spatial_fk_check"], torch[0]["spatial_fk_check"]
gap = lambda k: max(abs(x - y) for a, b in zip(ours[k], theirs[k]) for x, y in zip(a, b))
print(f"spatial FK, tsl against pytorch-kinematics at {len(ours['q'])} fixed configurations (float32): "
      f"max |pose difference| {gap('pose'):.1e}, max |gradient difference| {gap('grad'):.1e}")
PY
