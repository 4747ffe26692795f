"""Navigation-loop benchmark: median ms per step of each stage, for several agents.

The same measurement as ``sernav bench`` (see :mod:`sernav.experiments.bench`), for a list
of ``agent:noise`` pairs on the first episodes of hm3d-like val-mini, printed as one
markdown table. Goal (issue 4): mapping + frontiers + planning <= 10 ms median per step at
640x480 on one core (``map_plan`` also counts ``objects``, the lifting of detections to
object points; subtract it for the goal's narrower reading). Run, for one core::

    LP_NUM_THREADS=1 taskset -c 1 python benchmarks/bench_pipeline.py

(``LP_NUM_THREADS`` is Mesa llvmpipe's rasteriser thread count, set on the command line.)
"""

from __future__ import annotations

import argparse
import json

from sernav.experiments.bench import MAP_PLAN_STAGES, STAGES, BenchResult, run_bench
from sernav.experiments.config import EvalConfig
from sernav.policy.config import AgentConfig

DEFAULT_RUNS = ("frontier:oracle", "vlfm:gdino", "sernav:gdino")


def bench_one(run: str, args: argparse.Namespace) -> BenchResult:
    agent, _, noise = run.partition(":")
    base = EvalConfig()
    cfg = base.model_copy(
        update={
            "dataset": args.dataset,
            "split": args.split,
            "episodes": args.episodes,
            "agent": AgentConfig.model_validate({"name": agent}),
            "perception": base.perception.model_copy(update={"noise": noise or "gdino"}),
            "env": base.env.model_copy(update={"width": args.width, "height": args.height}),
        }
    )
    return run_bench(cfg)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="*", default=list(DEFAULT_RUNS), help="agent:noise pairs")
    parser.add_argument("--dataset", default="hm3d-like")
    parser.add_argument("--split", default="val-mini")
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    parser.add_argument("--json", action="store_true", help="one JSON object per run")
    args = parser.parse_args()
    columns = (*STAGES, "map_plan", "total")
    if not args.json:
        print(f"median ms/step, {args.width}x{args.height}, first {args.episodes} episodes")
        print("| run | steps | " + " | ".join(columns) + " |")
        print("|---" * (len(columns) + 2) + "|")
    for run in args.runs:
        result = bench_one(run, args)
        if args.json:
            print(json.dumps({"run": run, **result.to_json()}, sort_keys=True))
            continue
        stats = result.stats()
        cells = " | ".join(f"{stats[c].median_ms:.1f}" for c in columns)
        print(f"| {run} | {result.steps} | {cells} |")
    if not args.json:
        print(f"map_plan = {' + '.join(MAP_PLAN_STAGES)} of the same step (median of the sum)")


if __name__ == "__main__":
    main()
