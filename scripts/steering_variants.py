#!/usr/bin/env python3
"""The training variants for steering (docs/method.md, "Circle: steering for seconds"), one at a time.

    python3 scripts/steering_variants.py VARIANT STUDENT [--run runs/circle]

Copies the teacher of a finished Circle run (`tsl run --config configs/circle.toml` first) into
runs/steering/VARIANT-STUDENT, writes configs/circle.toml edited as the variant says, runs
`tsl transfer` and `tsl eval` for STUDENT there and prints one line: the transfer's wall time,
the Fig. 10 (fixed z, 10 actions) p50 and p99 and the 60-action steering p50 and p99 over the
in-region paths, all in % of L. `list` prints the variants.
"""

import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TSL = ROOT / "target" / "release" / "tsl"
PHASE = "\n[steering_training]"


ONE_STEP_BATCH = "batch = 2048 "


def without_phase(text):
    """configs/circle.toml without its [steering_training] table and with the first phase's
    batches of 4096: the paper's one-step TSL."""
    assert ONE_STEP_BATCH in text, "configs/circle.toml's [transfer] batch moved; update this script"
    return text.split(PHASE)[0].rstrip().replace(ONE_STEP_BATCH, "batch = 4096 ") + "\n"


def phase(steps, batch, horizon, lr="1e-3", hand=""):
    """A [steering_training] table; `hand` is the inside of its hand table (empty: the default hand)."""
    return (
        f"{PHASE}\nsteps = {steps}\nbatch = {batch}\nhorizon = {horizon}\npool_size = 16384\n"
        + (f"hand = {{ {hand} }}\n" if hand else "")
        + f"optim = {{ lr = {lr}, weight_decay = 0.0, lr_final_ratio = 0.05, threads = 2 }}\n"
    )


WIDE_HAND = "z_limit = 3.5"


def from_scratch(steps, batch, horizon):
    """Only the unrolled loss over steered codes, from a fresh student."""
    return lambda t: without_phase(t).replace(
        "posture_noise = 0.1 ", "posture_noise = 0.0\nsteering = { share = 1.0, max_steps = 0 } "
    ).replace("steps = 4000\nbatch = 4096 ", f"steps = {steps}\nbatch = {batch} ").replace("horizon = 1 ", f"horizon = {horizon} ")


VARIANTS = {
    "paper": ("the paper's one-step TSL", without_phase),
    "steered-pool": (
        "one-step TSL, half the pairs from 60-step steered teacher rollouts",
        lambda t: without_phase(t).replace(
            "posture_noise = 0.1 ", "posture_noise = 0.1\nsteering = { share = 0.5, max_steps = 60 } "
        ),
    ),
    "scratch-h20": ("unrolled, 20 actions, 1000 steps of 1024, from scratch", from_scratch(1000, 1024, 20)),
    "scratch-h40": ("unrolled, 40 actions, 1000 steps of 1024, from scratch", from_scratch(1000, 1024, 40)),
    "phase-h40-500": ("one-step TSL, then 40 actions, 500 steps of 1024", lambda t: without_phase(t) + phase(500, 1024, 40)),
    "phase-h20-1000": ("one-step TSL, then 20 actions, 1000 steps of 1024", lambda t: without_phase(t) + phase(1000, 1024, 20)),
    "phase-h40-1000": ("one-step TSL, then 40 actions, 1000 steps of 1024", lambda t: without_phase(t) + phase(1000, 1024, 40)),
    "phase-h30-1500": ("one-step TSL, then 30 actions, 1500 steps of 1024", lambda t: without_phase(t) + phase(1500, 1024, 30)),
    "phase-h20-3000": ("one-step TSL, then 20 actions, 3000 steps of 1024", lambda t: without_phase(t) + phase(3000, 1024, 20)),
    "phase-h20-4000x1024": ("one-step TSL, then 20 actions, 4000 steps of 1024", lambda t: without_phase(t) + phase(4000, 1024, 20)),
    "phase-h20-4000x512": ("one-step TSL, then 20 actions, 4000 steps of 512 (an earlier default)", lambda t: without_phase(t) + phase(4000, 512, 20)),
    "phase-h20-3000x256": (
        "one-step TSL, then 20 actions, 3000 steps of 256, lr 2e-3, codes up to 3.5",
        lambda t: without_phase(t) + phase(3000, 256, 20, "2e-3", WIDE_HAND),
    ),
    "default": (
        "configs/circle.toml as it is: one-step TSL in batches of 2048, then 20 actions, 3000 steps of 256, codes ~ N(0, 1.3^2 I)",
        lambda t: t,
    ),
}


def main():
    if len(sys.argv) < 2 or sys.argv[1] == "list":
        for name, (what, _) in VARIANTS.items():
            print(f"{name:20s} {what}")
        return
    variant, student = sys.argv[1], sys.argv[2]
    run = Path(sys.argv[sys.argv.index("--run") + 1]) if "--run" in sys.argv else ROOT / "runs" / "circle"
    if variant not in VARIANTS:
        sys.exit(f"unknown variant `{variant}`; `list` shows them")
    out = ROOT / "runs" / "steering" / f"{variant}-{student}"
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    for part in ["teacher", "expert", "records"]:
        shutil.copytree(run / part, out / part)
    config = VARIANTS[variant][1]((ROOT / "configs" / "circle.toml").read_text())
    (out / "config.toml").write_text(config)
    start = time.time()
    common = ["--config", str(out / "config.toml"), "--out", str(out), "--student", student]
    subprocess.run([TSL, "transfer", *common], check=True, capture_output=True)
    seconds = time.time() - start
    subprocess.run([TSL, "eval", *common], check=True, capture_output=True)
    s = json.loads((out / "summary.json").read_text())["students"][student]
    fixed, steering = s["distance_ratio"], s["steering"]["in_region_distance_ratio_final"]
    print(
        f"{variant} {student}: transfer {seconds:.1f} s; fixed z, 10 actions: p50 {100 * fixed['p50']:.3f} %"
        f" p99 {100 * fixed['p99']:.3f} %; steered, 60 actions, in region: p50 {100 * steering['p50']:.2f} %"
        f" p99 {100 * steering['p99']:.2f} %"
    )


if __name__ == "__main__":
    main()
