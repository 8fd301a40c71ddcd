"""The cut model's figure: the learning samples and the table, per laser height."""

from __future__ import annotations

import numpy as np

from estimation.cut import CutModel
from validation.compare.cut import CutSamples
from validation.reports.html import figure_png

__all__ = ["cut_model_figure"]


def cut_model_figure(model: CutModel, samples: CutSamples, *, shown: int = 3) -> bytes:
    """Offset along and across the walk over the cycle (stance, then swing), as PNG bytes.

    One column per laser height (at most ``shown``: the lowest, the seed's 0.1 m if learned,
    the highest); the samples as dots coloured by walker height, the table's median as a line
    with its ± 1 SD band. The phase axis runs 0-1 through stance and 1-2 through swing.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    heights = list(model.laser_heights_m)
    picked = [heights[0]] + ([0.1] if 0.1 in heights else []) + [heights[-1]]
    picked = list(dict.fromkeys(picked))[:shown]
    figure, axes = plt.subplots(
        2, len(picked), figsize=(5 * len(picked), 6), squeeze=False, constrained_layout=True
    )
    centres = (np.arange(model.bins) + 0.5) / model.bins
    for column, h in enumerate(picked):
        mine = samples.laser_height_m == h
        x = samples.fraction[mine] + np.where(samples.stance[mine], 0.0, 1.0)
        j = heights.index(h)
        table_x = np.concatenate([centres, 1.0 + centres])
        table = np.concatenate([model.stance[j], model.swing[j]])
        for row, (values, label) in enumerate(
            ((samples.along_m[mine], "along the walk"), (samples.across_m[mine], "across, out"))
        ):
            axis = axes[row, column]
            dots = axis.scatter(
                x, values * 100, s=2, c=samples.height_m[mine], cmap="viridis", alpha=0.5
            )
            mean, sd = table[:, row] * 100, table[:, 2 + row] * 100
            axis.plot(table_x, mean, color="black", lw=1.5, label="median")
            axis.fill_between(table_x, mean - sd, mean + sd, color="black", alpha=0.15,
                              label="± robust SD")  # fmt: skip
            axis.axvline(1.0, color="grey", ls=":", lw=1)
            axis.set_ylim(-25, 25) if row == 0 else axis.set_ylim(-10, 10)
            axis.set_xlim(0, 2)
            axis.set_ylabel(f"centre − ankle, {label} [cm]")
            axis.set_title(f"laser at {h:g} m" if row == 0 else "")
            axis.set_xlabel("stance (heel strike → toe-off) | swing (toe-off → heel strike)")
        axes[0, column].legend(fontsize=7, loc="upper right")
    figure.colorbar(dots, ax=axes[:, -1], label="walker height [m]")
    png = figure_png(figure, dpi=80)
    plt.close(figure)
    return png
