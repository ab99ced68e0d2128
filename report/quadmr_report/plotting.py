"""matplotlib helpers shared by the sections."""

import matplotlib.pyplot as plt
import numpy as np

from .common import finite


def subplots(nrows=1, ncols=1, w=5.2, h=3.6, **kw):
    return plt.subplots(nrows, ncols, figsize=(w * ncols, h * nrows), squeeze=False,
                        layout="constrained", **kw)


# One colour and marker per method in every figure of the page (issue 22): the strategies
# keep the colours Table 2 and the stability plots always had; every other method has its
# own.  Names are matched on their base ('mr-euler-forward/m=2' -> forward,
# 'arkode-mri/MIS_KW3' -> arkode-mri, 'cvode/klu' has its own entry).
STRATEGY_COLORS = {"interp": "#1f77b4", "forward": "#ff7f0e", "backward": "#2ca02c"}
METHOD_STYLES = {
    "mr-euler-interp": dict(color=STRATEGY_COLORS["interp"], marker="o"),
    "mr-euler-forward": dict(color=STRATEGY_COLORS["forward"], marker="o"),
    "mr-euler-backward": dict(color=STRATEGY_COLORS["backward"], marker="o"),
    "euler": dict(color="#d62728", marker="v"),
    "heun": dict(color="#e377c2", marker="<"),
    "rk4": dict(color="#000000", marker="s"),
    "arkode-erk": dict(color="#9467bd", marker="D"),
    "arkode-dirk": dict(color="#8c564b", marker="P"),
    "arkode-imex": dict(color="#bcbd22", marker="X"),
    "arkode-mri": dict(color="#17becf", marker="^"),
    "mri-adaptive": dict(color="#0b5d66", marker="*"),
    "cvode": dict(color="#7f7f7f", marker="h"),
    "cvode/dense": dict(color="#7f7f7f", marker="h"),
    "cvode/klu": dict(color="#4d4d4d", marker="p"),
    "cvode/gmres": dict(color="#a6a6a6", marker="H"),
}
_EXTRA_COLORS = ["#393b79", "#637939", "#8c6d31", "#843c39", "#7b4173", "#3182bd", "#e6550d", "#31a354"]


def method_style(method):
    """The colour and marker of a method, the same in every figure; an unknown name gets a
    fixed one derived from its text (not from its position in a list, which would change
    from figure to figure)."""
    name = str(method)
    if name in METHOD_STYLES:
        return dict(METHOD_STYLES[name])
    base = name.split(" ")[0].split("/")[0]
    for key in (name.split(" ")[0], base):
        if key in METHOD_STYLES:
            return dict(METHOD_STYLES[key])
    if base.startswith("mr-euler"):
        for s, c in STRATEGY_COLORS.items():
            if s in base:
                return dict(color=c, marker="o")
    h = sum(ord(ch) * (i + 1) for i, ch in enumerate(base))
    return dict(color=_EXTRA_COLORS[h % len(_EXTRA_COLORS)], marker="os^vDP*Xh<>"[h % 11])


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
