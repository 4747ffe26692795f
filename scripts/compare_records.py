"""Per-episode records of every agent before and after a change: identical but for timing.

Capture the records of frontier, vlfm, apexnav and the seven SER-Nav variants on hm3d-like
val-mini with gdino and yolo+gdino noise, once with the code before a change and once after,
then compare:

    python scripts/compare_records.py capture OUT_BEFORE --sernav /path/to/old/venv/bin/sernav
    python scripts/compare_records.py capture OUT_AFTER
    python scripts/compare_records.py compare OUT_BEFORE OUT_AFTER

``capture`` runs ``sernav eval`` once per agent configuration and noise (``--workers 2``, no
pictures) into ``OUT/<noise>/<agent>-<variant>/`` (``--noise`` picks the noises,
``--episodes N`` N spread episodes, ``--config AGENT-VARIANT`` only those configurations,
``--benchmark-version N`` that benchmark version);
``compare`` reads every ``episodes.jsonl`` of the configurations BEFORE holds and
exits non-zero, naming the first differing field, unless every record matches exactly
outside the timing fields (``seconds``, ``decision_ms``).
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any, get_args

from sernav.policy.config import AGENTS
from sernav.policy.sernav.params import Variant

#: Every agent, and SER-Nav in each of its variants (names from the package: written once).
CONFIGS = tuple((agent, "full") for agent in AGENTS if agent != "sernav") + tuple(
    ("sernav", variant) for variant in get_args(Variant)
)
NOISES = ("gdino", "yolo+gdino")
TIMING_FIELDS = ("seconds", "decision_ms")


def config_name(agent: str, variant: str) -> str:
    return f"{agent}-{variant}"


def capture(
    out: Path,
    sernav: str,
    workers: int,
    episodes: int | None,
    noises: list[str],
    configs: tuple[tuple[str, str], ...] = CONFIGS,
    benchmark_version: int | None = None,
) -> None:
    for noise in noises:
        for agent, variant in configs:
            cmd = [sernav, "eval", "--agent", agent, "--split", "val-mini", "--noise", noise]
            if agent == "sernav":
                cmd += ["--variant", variant]
            if episodes is not None:
                cmd += ["--episodes", str(episodes), "--pick", "spread"]
            if benchmark_version is not None:
                cmd += ["--benchmark-version", str(benchmark_version)]
            cmd += [
                "--workers",
                str(workers),
                "--no-save-viz",
                "--out",
                str(out / noise / config_name(agent, variant)),
            ]
            print(" ".join(cmd), flush=True)
            subprocess.run(cmd, check=True)


def load(folder: Path, ignore: tuple[str, ...] = ()) -> dict[str, dict[str, Any]]:
    records: dict[str, dict[str, Any]] = {}
    with (folder / "episodes.jsonl").open(encoding="utf-8") as f:
        for line in f:
            if line.strip():
                rec = json.loads(line)
                records[str(rec["key"])] = {
                    k: v for k, v in rec.items() if k not in TIMING_FIELDS and k not in ignore
                }
    return records


def compare(before: Path, after: Path, subset: bool = False, ignore: tuple[str, ...] = ()) -> int:
    problems = 0
    total = 0
    names = [
        f"{n}/{config_name(a, v)}"
        for n in NOISES
        for a, v in CONFIGS
        if (before / n / config_name(a, v)).is_dir()
    ]
    left_out = [
        f"{n}/{config_name(a, v)}"
        for n in NOISES
        for a, v in CONFIGS
        if (before / n).is_dir() and not (before / n / config_name(a, v)).is_dir()
    ]
    if left_out:
        print(f"not captured in {before} (not compared): {', '.join(left_out)}")
    for name in names:
        missing = [d for d in (before, after) if not (d / name / "episodes.jsonl").is_file()]
        if missing:
            print(f"{name}: no records in {', '.join(str(d) for d in missing)}")
            problems += 1
            continue
        a, b = load(before / name, ignore), load(after / name, ignore)
        if subset and set(b) <= set(a):
            a = {k: a[k] for k in b}
        if set(a) != set(b):
            print(f"{name}: episode sets differ ({len(a)} vs {len(b)} records)")
            problems += 1
            continue
        diff = [k for k in sorted(a) if a[k] != b[k]]
        total += len(a)
        if diff:
            k = diff[0]
            fields = sorted(f for f in set(a[k]) | set(b[k]) if a[k].get(f) != b[k].get(f))
            print(f"{name}: {len(diff)} of {len(a)} records differ; first {k}: {fields}")
            problems += 1
        else:
            print(f"{name}: {len(a)} records identical (timing fields aside)")
    print(f"{total} records compared, {problems} configuration(s) differ")
    return 1 if problems else 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    cap = sub.add_parser("capture", help="run every agent configuration into OUT")
    cap.add_argument("out", type=Path)
    cap.add_argument("--sernav", default=shutil.which("sernav") or "sernav")
    cap.add_argument("--workers", type=int, default=2)
    cap.add_argument("--episodes", type=int, default=None)
    cap.add_argument("--noise", action="append", choices=NOISES, default=None)
    cap.add_argument(
        "--config",
        action="append",
        choices=[config_name(a, v) for a, v in CONFIGS],
        default=None,
        help="only this agent configuration (repeatable; default: every one)",
    )
    cap.add_argument(
        "--benchmark-version",
        type=int,
        default=None,
        help="run this benchmark version (default: the code's default); e.g. 2 to check "
        "that version 2's records are unchanged after the default moved",
    )
    cmp = sub.add_parser("compare", help="compare two captures")
    cmp.add_argument("before", type=Path)
    cmp.add_argument("after", type=Path)
    cmp.add_argument(
        "--subset",
        action="store_true",
        help="AFTER may hold fewer episodes (e.g. --episodes N): compare those only",
    )
    cmp.add_argument(
        "--ignore",
        action="append",
        default=[],
        metavar="FIELD",
        help="leave FIELD out too (e.g. 'run', the run digest records carry since issue 33)",
    )
    args = parser.parse_args()
    if args.command == "capture":
        chosen = tuple(
            (a, v) for a, v in CONFIGS if args.config is None or config_name(a, v) in args.config
        )
        noises = args.noise or list(NOISES)
        capture(
            args.out,
            args.sernav,
            args.workers,
            args.episodes,
            noises,
            chosen,
            args.benchmark_version,
        )
        return 0
    return compare(args.before, args.after, args.subset, tuple(args.ignore))


if __name__ == "__main__":
    sys.exit(main())
