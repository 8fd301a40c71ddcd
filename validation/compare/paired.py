"""Paired comparison of evaluations made on the same trials.

Two evaluations with the same seed, scenario, scene and walkers run every controller on the
same pedestrians with the same sensor noise (:func:`~validation.compare.evaluation.evaluate`),
whatever else differs between them: the estimator, the landing rule, a tracker parameter. Their
runs pair by (trial, controller), and for a yes/no outcome such as a collision only the
discordant pairs carry information about the difference: McNemar's exact test (McNemar 1947;
Agresti, *Categorical Data Analysis*, 3rd ed., § 11.1) is the two-sided binomial test of the
"only A" count among the discordant pairs against 1/2. The difference of the rates gets a
Wald 95 % interval from the paired variance (Agresti § 11.1.3), so a reader sees the size of
the difference beside its p-value.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "PAIRED_RATES",
    "PairedRate",
    "format_paired",
    "mcnemar_exact",
    "paired_figure",
    "paired_rates",
]

PAIRED_RATES = ("success", "collision", "blocking", "furniture_collision", "timeout")
"""The outcomes compared, in the table's order."""


def mcnemar_exact(only_a: int, only_b: int) -> float:
    """McNemar's exact two-sided p-value from the discordant pair counts.

    The two-sided binomial test of ``only_a`` successes in ``only_a + only_b`` trials with
    p = 1/2 (the probabilities no larger than the observed one, summed); 1 with no
    discordant pair.

    Raises:
        ValueError: For a negative count.
    """
    if only_a < 0 or only_b < 0:
        raise ValueError(f"discordant counts must be >= 0, got {only_a} and {only_b}")
    n = only_a + only_b
    if n == 0:
        return 1.0
    k = min(only_a, only_b)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2**n  # exact integers: any n
    return min(1.0, 2.0 * tail)


@dataclass(frozen=True)
class PairedRate:
    """One outcome of one controller, A against B over their shared runs.

    Attributes:
        controller: The controller's name.
        rate: The outcome's name (one of :data:`PAIRED_RATES`).
        pairs: Runs in both evaluations.
        count_a: Runs of A with the outcome.
        count_b: Runs of B with the outcome.
        only_a: Pairs where A has it and B not.
        only_b: Pairs where B has it and A not.
    """

    controller: str
    rate: str
    pairs: int
    count_a: int
    count_b: int
    only_a: int
    only_b: int

    @property
    def p_value(self) -> float:
        """McNemar's exact two-sided p-value."""
        return mcnemar_exact(self.only_a, self.only_b)

    @property
    def difference(self) -> float:
        """B's rate minus A's over the pairs."""
        return (self.count_b - self.count_a) / self.pairs

    @property
    def difference_ci95(self) -> tuple[float, float]:
        """The Wald 95 % interval of :attr:`difference` with the paired variance."""
        n = self.pairs
        p_a, p_b = self.only_a / n, self.only_b / n
        se = math.sqrt(max(p_a + p_b - (p_b - p_a) ** 2, 0.0) / n)
        return self.difference - 1.959964 * se, self.difference + 1.959964 * se

    def to_dict(self) -> dict[str, object]:
        """JSON-ready."""
        low, high = self.difference_ci95
        return {
            "controller": self.controller,
            "rate": self.rate,
            "pairs": self.pairs,
            "count_a": self.count_a,
            "count_b": self.count_b,
            "only_a": self.only_a,
            "only_b": self.only_b,
            "difference": self.difference,
            "difference_ci95": [low, high],
            "p_value": self.p_value,
        }


def paired_rates(
    rows_a: Sequence[dict[str, object]],
    rows_b: Sequence[dict[str, object]],
    rates: Sequence[str] = PAIRED_RATES,
) -> list[PairedRate]:
    """Each controller's outcomes in A against B, over the runs both made.

    Args:
        rows_a: Outcome rows of evaluation A (``results.parquet``), with ``trial`` and
            ``controller``.
        rows_b: Those of B.
        rates: The yes/no outcomes to compare.

    Returns:
        Per controller in both (A's order), per rate.

    Raises:
        ValueError: If the evaluations share no run, or a row lacks an outcome.
    """

    def by_run(rows: Sequence[dict[str, object]]) -> dict[tuple[int, str], dict[str, object]]:
        return {(int(str(r["trial"])), str(r["controller"])): r for r in rows}

    a, b = by_run(rows_a), by_run(rows_b)
    shared = [key for key in a if key in b]
    if not shared:
        raise ValueError("the evaluations share no (trial, controller) run to pair")
    out = []
    for controller in dict.fromkeys(key[1] for key in shared):
        keys = [key for key in shared if key[1] == controller]
        for rate in rates:
            try:
                has_a = [bool(a[key][rate]) for key in keys]
                has_b = [bool(b[key][rate]) for key in keys]
            except KeyError as err:
                raise ValueError(f"an outcome row lacks {err.args[0]!r}") from err
            out.append(
                PairedRate(
                    controller,
                    rate,
                    len(keys),
                    sum(has_a),
                    sum(has_b),
                    sum(x and not y for x, y in zip(has_a, has_b, strict=True)),
                    sum(y and not x for x, y in zip(has_a, has_b, strict=True)),
                )
            )
    return out


def format_paired(compared: Sequence[PairedRate], name_a: str, name_b: str) -> str:
    """The comparison as a Markdown table (what ``pedlab compare`` prints)."""
    lines = [
        f"| controller | outcome | pairs | {name_a} | {name_b} | only {name_a} | only {name_b} "
        "| B − A [95 % CI] | McNemar p |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for c in compared:
        low, high = c.difference_ci95
        lines.append(
            f"| {c.controller} | {c.rate} | {c.pairs} | {c.count_a / c.pairs:.1%} | "
            f"{c.count_b / c.pairs:.1%} | {c.only_a} | {c.only_b} | {c.difference:+.1%} "
            f"[{low:+.1%}, {high:+.1%}] | {c.p_value:.3g} |"
        )
    return "\n".join(lines) + "\n"


def paired_figure(
    comparisons: Sequence[Sequence[PairedRate]],
    labels: Sequence[str],
    rates: Sequence[str] = ("success", "collision", "blocking"),
) -> bytes:
    """Each evaluation's rates with Clopper-Pearson 95 % intervals, per controller (PNG).

    Args:
        comparisons: For each evaluation after the first, :func:`paired_rates` against the
            first (whose own rates they carry as ``count_a``).
        labels: The evaluations' names, the first one's first.
        rates: The outcomes drawn, one panel each.

    Each bar after the first is marked with McNemar's p against the first.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from validation.reports.html import figure_png
    from validation.run.outcome import clopper_pearson

    controllers = list(dict.fromkeys(c.controller for c in comparisons[0]))
    figure, axes = plt.subplots(
        1, len(rates), figsize=(4.2 * len(rates), 3.4), squeeze=False, constrained_layout=True
    )
    width = 0.8 / len(labels)
    for axis, rate in zip(axes[0], rates, strict=True):
        for j, label in enumerate(labels):
            values, lows, highs, notes = [], [], [], []
            for controller in controllers:
                mine = [
                    c
                    for c in (comparisons[max(j - 1, 0)])
                    if c.controller == controller and c.rate == rate
                ]
                if not mine:
                    values.append(float("nan"))
                    lows.append(0.0)
                    highs.append(0.0)
                    notes.append("")
                    continue
                c = mine[0]
                count = c.count_a if j == 0 else c.count_b
                low, high = clopper_pearson(count, c.pairs)
                value = count / c.pairs
                values.append(100 * value)
                lows.append(100 * (value - low))
                highs.append(100 * (high - value))
                notes.append("" if j == 0 else f"p={c.p_value:.2g}")
            x = np.arange(len(controllers)) + (j - (len(labels) - 1) / 2) * width
            axis.bar(x, values, width, yerr=[lows, highs], capsize=3, label=label)
            for xi, value, high, note in zip(x, values, highs, notes, strict=True):
                if note and math.isfinite(value):
                    axis.text(xi, value + high + 1, note, ha="center", fontsize=7)
        axis.set_xticks(np.arange(len(controllers)), controllers, fontsize=8)
        axis.set_ylabel(f"{rate} [%]")
        top = axis.get_ylim()[1]
        axis.set_ylim(0, 105 if rate == "success" else 1.12 * top)
    axes[0][0].legend(fontsize=7, loc="lower left")
    png = figure_png(figure)
    plt.close(figure)
    return png
