"""``pedlab compare``: evaluations of the same trials, paired run by run."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from validation.cli.arguments import Runner

__all__ = ["register"]

SHARED = ("seed", "base", "scene", "walkers")
"""The settings that make two evaluations' trials the same."""


def register(commands: Any) -> dict[str, Runner]:
    """Add ``compare`` to the CLI's subcommands; returns their runners."""
    compare = commands.add_parser(
        "compare",
        help="pair evaluations of the same trials (McNemar's exact test)",
        description="Pair the runs of two or more `pedlab evaluate` folders made with the same "
        "seed, scenario, scene and walkers (so the same pedestrians and sensor noise), each "
        "against the first, and print per controller the success, collision, blocking, "
        "furniture and timeout rates, the discordant pairs, the difference with a 95 %% "
        "interval and McNemar's exact p-value. With -o, writes paired.md, paired.json and "
        "paired.png (the rates with 95 %% intervals, p against the first).",
    )
    compare.add_argument("folders", type=Path, nargs="+", metavar="DIR", help="evaluation folders")
    compare.add_argument(
        "-o",
        "--output",
        type=Path,
        default=None,
        help="folder to write paired.md, paired.json and paired.png",
    )
    return {"compare": _run_compare}


def _evaluation(folder: Path) -> tuple[dict[str, Any], list[dict[str, object]]]:
    """An evaluation folder's settings and outcome rows."""
    import json

    import pyarrow.parquet as pq

    summary, results = folder / "summary.json", folder / "results.parquet"
    if not (summary.is_file() and results.is_file()):
        raise ValueError(
            f"{folder}: not a finished evaluation (expected summary.json and results.parquet "
            "from `pedlab evaluate`)"
        )
    from validation.run.outcome import rescore_success

    settings = json.loads(summary.read_text(encoding="utf-8")).get("settings", {})
    rows = pq.read_table(results).to_pylist()
    for row in rows:  # an evaluation of an earlier version scored as this one scores
        rescore_success(folder, row)
    return settings, rows


def _label(settings: dict[str, Any]) -> str:
    """A short name for an evaluation: what estimated its persons."""
    if settings.get("estimator", "tracker") == "oracle":
        delay = float(settings.get("oracle_delay_s") or 0.0)
        return "oracle" + (f"+{delay:g}s" if delay else "")
    rule = settings.get("landing_rule")
    return f"tracker/{rule}" if rule else "tracker"


def _run_compare(args: argparse.Namespace) -> int:
    from common.files import strict_json, write_atomic
    from validation.compare.paired import format_paired, paired_figure, paired_rates

    if len(args.folders) < 2:
        raise ValueError(f"compare needs two or more evaluation folders, got {len(args.folders)}")
    evaluations = [_evaluation(folder) for folder in args.folders]
    (first, rows_a), folder_a = evaluations[0], args.folders[0]
    shared = {key: first.get(key) for key in SHARED}
    labels = [_label(settings) for settings, _ in evaluations]
    if len(set(labels)) < len(labels):  # two of the same kind: their folders tell them apart
        labels = [str(folder) for folder in args.folders]
    parts, payload, comparisons = [], [], []
    for (settings, rows_b), folder, label in zip(
        evaluations[1:], args.folders[1:], labels[1:], strict=True
    ):
        other = {key: settings.get(key) for key in SHARED}
        if other != shared:
            raise ValueError(
                f"{folder} evaluated other trials ({other}) than {folder_a} ({shared}): only "
                "evaluations with the same seed, scenario, scene and walkers pair"
            )
        compared = paired_rates(rows_a, rows_b)
        comparisons.append(compared)
        parts.append(
            f"## {labels[0]} (A) against {label} (B)\n\n" + format_paired(compared, "A", "B")
        )
        payload.append(
            {"a": str(folder_a), "b": str(folder), "rates": [c.to_dict() for c in compared]}
        )
    text = "\n".join(parts)
    print(text, end="")
    if args.output is not None:
        args.output.mkdir(parents=True, exist_ok=True)
        write_atomic(args.output / "paired.md", f"# Paired comparison ({shared})\n\n{text}")
        write_atomic(
            args.output / "paired.json", strict_json({"settings": shared, "pairs": payload})
        )
        write_atomic(args.output / "paired.png", paired_figure(comparisons, labels))
        print(f"wrote {args.output}: paired.md, paired.json, paired.png")
    return 0
