"""Per-stage CPU milliseconds per step of whole episodes (``sernav bench``, on CPU time).

``sernav bench`` times stages with the wall clock, which on a shared machine measures the
other jobs as much as ours. This runs the same bench (:func:`sernav.experiments.bench.run_bench`)
with the stage clock on this process's CPU time, and Mesa's llvmpipe rasterising in the
calling thread (``LP_NUM_THREADS=0``, set here before the renderer's GL context exists), so
every stage's CPU time is counted and nothing else's is. Prints one JSON object: per-stage
median / mean ms per step, the steps and the load average before and after; with
``--by-step K`` also the stages of steps ``[0, K)``, ``[K, 2K)``, ... of their episodes (how a
step's cost grows with the episode's maps)::

    python benchmarks/bench_stages.py --agent sernav --episodes 3
    python benchmarks/bench_stages.py --split val --episodes 12 --pick spread --by-step 100

Run it beside another checkout (``PYTHONPATH=/other/src python benchmarks/bench_stages.py``)
for before / after comparisons; CPU time still grows somewhat on a loaded machine (caches),
so compare runs taken side by side.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import time

os.environ["LP_NUM_THREADS"] = "0"  # before any GL context: the rasteriser is this thread

import sernav.experiments.bench as bench_module
from sernav.experiments.config import EvalConfig
from sernav.policy.config import AgentConfig


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agent", default="sernav")
    parser.add_argument("--dataset", default="hm3d-like")
    parser.add_argument("--split", default="val-mini")
    parser.add_argument("--noise", default="gdino")
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--pick", choices=["first", "spread"], default="first")
    parser.add_argument("--by-step", type=int, default=0, metavar="K")
    args = parser.parse_args()
    base = EvalConfig()
    config = base.model_copy(
        update={
            "dataset": args.dataset,
            "split": args.split,
            "episodes": args.episodes,
            "pick": args.pick,
            "agent": AgentConfig.model_validate({"name": args.agent}),
            "perception": base.perception.model_copy(update={"noise": args.noise}),
        }
    )
    # The bench builds its clock by this name: give it the process's CPU time.
    bench_module.StageClock = functools.partial(  # type: ignore[misc]
        bench_module.StageClock, clock=time.process_time
    )
    load_before = os.getloadavg()
    result = bench_module.run_bench(config)
    out = {
        "agent": args.agent,
        "noise": args.noise,
        "episodes": args.episodes,
        "steps": result.steps,
        "clock": "process CPU time",
        "pick": args.pick,
        "stages_ms": {k: vars(v) for k, v in result.stats().items()},
        "load_before": [round(x, 2) for x in load_before],
        "load_after": [round(x, 2) for x in os.getloadavg()],
    }
    if args.by_step > 0:
        out["by_episode_step"] = {
            str(first): {"steps": part.steps, **{k: vars(v) for k, v in part.stats().items()}}
            for first, part in result.by_episode_step(args.by_step).items()
        }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
