"""matplotlib helpers shared by the sections."""

import matplotlib.pyplot as plt
import numpy as np

from .common import finite


def subplots(nrows=1, ncols=1, w=5.2, h=3.6, **kw):
    return plt.subplots(nrows, ncols, figsize=(w * ncols, h * nrows), squeeze=False,
                        layout="constrained", **kw)


def marker_cycle(i):
    colors = plt.get_cmap("tab10").colors
    return dict(color=colors[i % 10], marker="os^vDP*Xh<>"[(i // 10) % 11])


def outside_legend(ax, **kw):
    handles, _ = ax.get_legend_handles_labels()
    if handles:
        ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize="small", frameon=False, **kw)


def log_if_wide(ax, axis, values):
    v = finite(values)
    if len(v) and v.min() > 0 and v.max() / v.min() > 100:
        (ax.set_xscale if axis == "x" else ax.set_yscale)("log")


def boxplot(ax, groups, labels, ylabel, highlight=()):
    """One box per group with the runs drawn over it, so 5 runs are not read as a distribution."""
    data = [finite(g) for g in groups]
    keep = [i for i, d in enumerate(data) if len(d)]
    if not keep:
        ax.text(0.5, 0.5, "no finite values", ha="center", transform=ax.transAxes)
        return
    bp = ax.boxplot([data[i] for i in keep], showmeans=True, patch_artist=True)
    for j, i in enumerate(keep):
        bp["boxes"][j].set_facecolor("#f6c28b" if labels[i] in highlight else "#cfe0f3")
        xs = j + 1 + np.linspace(-0.12, 0.12, len(data[i])) if len(data[i]) > 1 else [j + 1]
        ax.plot(xs, data[i], ".", color="k", alpha=0.5, ms=3)
    ax.set_xticks(range(1, len(keep) + 1), [labels[i] for i in keep], rotation=30, ha="right")
    ax.set_ylabel(ylabel)
    ax.grid(axis="y", alpha=0.3)


def facet_axes(row_keys, col_keys, w=4.4, h=3.3):
    fig, axs = subplots(len(row_keys), len(col_keys), w=w, h=h)
    return fig, {(r, c): axs[i][j] for i, r in enumerate(row_keys) for j, c in enumerate(col_keys)}
