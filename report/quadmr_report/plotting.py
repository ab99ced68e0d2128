"""matplotlib helpers shared by the sections."""

import colorsys

import matplotlib.pyplot as plt
import numpy as np

from .common import finite


def subplots(nrows=1, ncols=1, w=5.2, h=3.6, **kw):
    return plt.subplots(nrows, ncols, figsize=(w * ncols, h * nrows), squeeze=False,
                        layout="constrained", **kw)


# One colour and marker per line in every figure of the page: a line's style is a function of
# its full name alone ("method" or "method partition", e.g. 'mr-euler-interp/m=2 rotors'),
# never of its position in a list, so the same line looks the same in every figure.
#   colour: the family's hue (the strategies keep the colours Table 2 and the stability plots
#           always had), a darker or lighter shade per partition;
#   marker: the family's own for the plain method, else one per variant (m=4, /dirk, /scalar).
# Distinct lines of the stored results get distinct (colour, marker) pairs (test_styles.py).
STRATEGY_COLORS = {"interp": "#1f77b4", "forward": "#ff7f0e", "backward": "#2ca02c"}
FAMILY_STYLES = {  # longest prefix first when matched
    "mr-euler-interp": ("#1f77b4", "8"),
    "mr-euler-forward": ("#ff7f0e", "8"),
    "mr-euler-backward": ("#2ca02c", "8"),
    "euler": ("#d62728", "v"),
    "heun": ("#e377c2", "<"),
    "rk4": ("#000000", "s"),
    "arkode-erk": ("#9467bd", "D"),
    "arkode-dirk": ("#8c564b", "P"),
    "arkode-imex": ("#bcbd22", "X"),
    "arkode-mri": ("#17becf", "^"),
    "mri-adaptive": ("#0b5d66", "*"),
    "esdirk": ("#8c6d31", "H"),
    "erk-adaptive": ("#7b4173", "d"),
    "cvode": ("#7f7f7f", "h"),
    "cvode/klu": ("#4d4d4d", "p"),
    "cvode/gmres": ("#a6a6a6", "H"),
}
# Variants by the rest of the method's name: m first (the markers the mr-euler panels have
# always used), then the inner methods, tables and paths.
VARIANT_MARKERS = {
    "m=1": "v", "m=2": "o", "m=4": "s", "m=8": "^", "m=16": "D", "m=32": "p",
    "m=2/exponential": "P", "m=4/exponential": "X", "m=8/exponential": "<", "m=16/exponential": ">",
    "dirk": "X", "ERK33a": "<", "ERK33a/dirk": ">", "ERK45a": "v", "ERK45a/dirk": "^",
    "scalar": "x", "dense": "8", "klu": "p", "gmres": "H", "BDF": "d",
    "MIS_KW3": "<", "MRI_GARK_ERK45a": ">", "BOGACKI_SHAMPINE_4_2_3": "<", "DORMAND_PRINCE_7_4_5": ">",
    "ARK324L2SA": "X", "m=16/ARKODE_ESDIRK324L2SA_4_2_3": "p", "m=4/ARKODE_ESDIRK324L2SA_4_2_3": "P",
}
_MARKERS = "os^vDP*Xh<>pHd"
# Variants of one family that share a figure also differ in hue (degrees on the colour
# wheel), so the mri-adaptive and the cvode variants do not read as one teal or one grey.
VARIANT_HUES = {"dirk": 35, "ERK33a": -30, "ERK33a/dirk": 20, "ERK45a": 60, "ERK45a/dirk": -55}
# Partitions as shades of the family's hue: 0 keeps it, < 0 darkens, > 0 lightens.
# Each partition its own shade.
PARTITION_SHADES = {"": 0.0, "none": 0.0, "paper": -0.3, "attitude": 0.4, "rates": -0.55, "suggested": 0.6,
                    "rotors": 0.25, "rotors+rates": -0.4}
_EXTRA_SHADES = (0.25, -0.6, 0.6, -0.15, 0.15)


def _family(method):
    keys = [k for k in FAMILY_STYLES if method == k or method.startswith(k + "/")]
    return max(keys, key=len) if keys else None


def _stable_hash(text):
    return sum(ord(ch) * (i + 1) for i, ch in enumerate(text))


def _turn(color, degrees):
    rgb = [int(color[i:i + 2], 16) / 255.0 for i in (1, 3, 5)]
    h, s, v = colorsys.rgb_to_hsv(*rgb)
    rgb = colorsys.hsv_to_rgb((h + degrees / 360.0) % 1.0, s, v)
    return "#%02x%02x%02x" % tuple(int(round(255 * c)) for c in rgb)


def _shade(color, amount):
    rgb = [int(color[i:i + 2], 16) / 255.0 for i in (1, 3, 5)]
    target = 1.0 if amount > 0 else 0.0
    rgb = [c + abs(amount) * (target - c) for c in rgb]
    return "#%02x%02x%02x" % tuple(int(round(255 * c)) for c in rgb)


def is_method(name):
    """True when a line's name starts with a registered integrator's name."""
    return _family(str(name).replace(" on ", " ").partition(" ")[0]) is not None


def method_style(name):
    """The colour and marker of a line, from its full name alone ('method' or 'method
    partition'; 'method on partition' too): the same in every figure."""
    text = str(name).replace(" on ", " ")
    method, _, partition = text.partition(" ")
    partition = partition.strip()
    fam = _family(method)
    if fam is None:  # an unregistered name: a fixed style from its text
        h = _stable_hash(method)
        color, marker = "#%06x" % (0x202020 + (h * 2654435761) % 0xC0C0C0), _MARKERS[h % len(_MARKERS)]
        variant = ""
    else:
        color, marker = FAMILY_STYLES[fam]
        variant = method[len(fam) + 1:]
    if variant:
        marker = VARIANT_MARKERS.get(variant, _MARKERS[_stable_hash(variant) % len(_MARKERS)])
        if variant in VARIANT_HUES:
            color = _turn(color, VARIANT_HUES[variant])
    shade = PARTITION_SHADES.get(partition, _EXTRA_SHADES[_stable_hash(partition) % len(_EXTRA_SHADES)])
    return dict(color=_shade(color, shade) if shade else color, marker=marker)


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
