"""Publication-quality figures of the report (matplotlib, Agg backend, PNG).

Each function takes plain data (lists and dicts, SI units) and writes one PNG
atomically; none of them solves anything. What the figures promise a reader:

* legends outside the data (below the panels, or in an empty grid cell);
* the vertical range of a curve panel covers every FEM point with a margin,
  so no marker sits on an edge; a reduced-model curve entirely outside that
  range is named in its panel's title and in the notes the function returns
  (for the caption), never left in the legend unexplained;
* overlapping curves stay distinguishable: each model curve has its own line
  style and marker (:func:`model_style`);
* one colour range per panel in the shape galleries.
"""

import re

import numpy as np

from platetheory.files import atomic_path

__all__ = ["curve_figure", "shape_gallery", "work_precision_figure", "model_style", "FIGURE_STYLE",
           "FEM_MARGIN"]

FIGURE_STYLE = {
    "figure.dpi": 110, "savefig.dpi": 150, "font.size": 10, "axes.grid": True, "grid.alpha": 0.3,
    "axes.spines.top": False, "axes.spines.right": False, "legend.frameon": True, "legend.framealpha": 0.85,
    "legend.edgecolor": "none",
}

FEM_MARGIN = 0.08
"""Margin (fraction of the FEM data's span) added below and above the FEM points of a curve panel."""

_MODEL_STYLES = (("-", "o"), ("--", "s"), ("-.", "^"), (":", "D"), ((0, (6, 2, 1, 2, 1, 2)), "v"),
                 ((0, (1, 1)), "P"), ((0, (8, 3)), "X"))


def _mpl():
    """``(pyplot, cm, colors)`` on the Agg backend, imported on first use so that importing this module is cheap."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import cm, colors, pyplot

    return pyplot, cm, colors


def model_style(k: int) -> tuple:
    """Line style and marker of the ``k``-th model curve, so that curves lying on each other stay apart.

    >>> model_style(0), model_style(1)
    (('-', 'o'), ('--', 's'))
    """
    return _MODEL_STYLES[k % len(_MODEL_STYLES)]


def _save(fig, path):
    """Write ``fig`` to ``path`` atomically, so no partial PNG is ever left."""
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format="png", bbox_inches="tight")
    finally:
        _mpl()[0].close(fig)


def _fem_limits(panel):
    """``(lo, hi)`` covering every FEM and reference point of ``panel`` with :data:`FEM_MARGIN`, or None."""
    ys = [float(y) for s in panel["series"] if s["kind"] in ("fem", "reference") for y in s["y"]
          if np.isfinite(y)]
    if not ys:
        return None
    lo, hi = min(min(ys), 0.0) if panel.get("include_zero", True) else min(ys), max(ys)
    span = hi - lo or abs(hi) or 1.0
    return lo - FEM_MARGIN * span, hi + FEM_MARGIN * span


def _plain(text):
    """Mathtext as plain text, for captions: ``$\\alpha$ = 0.7`` -> ``alpha = 0.7``."""
    return re.sub(r"[$\\]", "", text)


def _draw_series(ax, s, k):
    """One series on ``ax``: FEM markers (open where unstable), model lines with markers, references dashed."""
    color = s.get("color", f"C{k % 10}")
    x, y = np.asarray(s["x"], float), np.asarray(s["y"], float)
    if s["kind"] == "fem":
        stable = np.asarray(s.get("stable", [True] * len(x)), dtype=object)
        crossed = np.array(s.get("self_contact", [False] * len(x)), dtype=bool)
        filled = np.array([v is not False for v in stable], dtype=bool) & ~crossed
        opened = ~filled & ~crossed
        ax.plot(x, y, s.get("line", "-"), color=color, lw=1.0, alpha=0.6)
        ax.plot(x[filled], y[filled], s.get("marker", "o"), color=color, label=s["label"], zorder=3)
        if opened.any():
            ax.plot(x[opened], y[opened], s.get("marker", "o"), mfc="white", color=color, zorder=3,
                    label=f"{s['label']}, unstable")
        if crossed.any():
            ax.plot(x[crossed], y[crossed], "X", color="0.5", ms=8, zorder=4, label="passes through itself")
    elif s["kind"] == "model":
        line, marker = s.get("style", ("-", None))
        ax.plot(x, y, linestyle=line, marker=marker, markevery=max(1, len(x) // 5), mfc="none", ms=5,
                color=color, lw=1.4, label=s["label"])
    else:
        ax.plot(x, y, linestyle=s.get("line", "--"), color=color, lw=1.2, label=s["label"])


def curve_figure(path: str, panels: list[dict], title: str | None = None, ncols: int | None = None) -> list[str]:
    """Curves versus a parameter, one panel per entry of ``panels``, in a grid of ``ncols`` columns.

    Parameters
    ----------
    path : str
    panels : list of dict
        ``{"xlabel", "ylabel", "series": [...], "title", "logx", "logy", "include_zero"}``
        (the last four optional); each series is ``{"label", "x", "y", "kind"}``
        with ``kind`` "fem" (markers; filled where ``"stable"`` is True, open
        where False), "model" (line with markers, ``"style"`` from
        :func:`model_style`) or "reference" (dashed line). On linear axes the
        y range covers the FEM and reference points (:data:`FEM_MARGIN`; zero
        included unless ``include_zero`` is False); model curves may leave it.
    title : str, optional
    ncols : int, optional
        Columns of the grid (default: all panels in one row).

    Returns
    -------
    list of str
        One sentence per model series that lies entirely outside its panel's
        y range (for the caption); empty when every curve is visible.
    """
    plt = _mpl()[0]
    ncols = ncols or len(panels)
    nrows = -(-len(panels) // ncols)
    notes = []
    with plt.rc_context(FIGURE_STYLE):
        fig, axes = plt.subplots(nrows, ncols, figsize=(5.2 * ncols, 3.9 * nrows), squeeze=False)
        handles: dict = {}  # legend entry of each label
        models: set = set()  # labels of model curves
        shown: set = set()  # labels visible in at least one panel
        for ax, panel in zip(axes.flat, panels):
            for k, s in enumerate(panel["series"]):
                _draw_series(ax, s, k)
            ax.set_xlabel(panel["xlabel"])
            ax.set_ylabel(panel["ylabel"])
            if panel.get("logx"):
                ax.set_xscale("log")
            if panel.get("logy"):
                ax.set_yscale("log")
            limits = None if panel.get("logy") else _fem_limits(panel)
            off = []  # (label, "above" or "below", smallest, largest) of the curves outside the range
            if limits is not None:
                ax.set_ylim(*limits)
                for s in panel["series"]:
                    y = np.asarray(s["y"], float)
                    if s["kind"] == "model" and len(y) and not ((y >= limits[0]) & (y <= limits[1])).any():
                        side = "above" if np.nanmin(y) > limits[1] else "below"
                        off.append((s["label"], side, np.nanmin(y), np.nanmax(y)))
            ax.set_title("\n".join([panel.get("title", "")] + [f"off scale {side}: {label}"
                                                                for label, side, _, _ in off]).strip(), fontsize=9)
            notes += [f"In the panel '{_plain(panel.get('title', ''))}' the curve {label} lies entirely {side} "
                      f"the plotted range (from {lo:.3g} to {hi:.3g})." for label, side, lo, hi in off]
            for handle, label in zip(*ax.get_legend_handles_labels()):
                handles.setdefault(label, handle)
            models |= {s["label"] for s in panel["series"] if s["kind"] == "model"}
            shown |= {s["label"] for s in panel["series"]} - {label for label, *_ in off}
        labels = [f"{label} (off scale)" if label in models - shown else label for label in handles]
        spare = list(axes.flat[len(panels):])
        for ax in spare:
            ax.set_axis_off()
        if handles and spare:
            spare[0].legend(handles.values(), labels, loc="center", fontsize=8)
        elif handles:
            fig.legend(handles.values(), labels, loc="upper center", bbox_to_anchor=(0.5, 0.0),
                       ncol=min(3, len(handles)), fontsize=8, frameon=False)
        if title:
            fig.suptitle(title)
        fig.tight_layout()
        _save(fig, path)
    return notes


def _colour_range(J):
    """The colour range of one panel; a uniform ``J`` gets a small band around it instead of a zero span."""
    colors = _mpl()[2]
    lo, hi = float(J.min()), float(J.max())
    if hi - lo <= 1e-9 * max(abs(hi), 1.0):
        lo, hi = lo - 5e-3 * abs(lo or 1.0), hi + 5e-3 * abs(hi or 1.0)
    return colors.Normalize(lo, hi)


def shape_gallery(path: str, items: list[dict], ncols: int = 3, title: str | None = None) -> None:
    """Deformed top faces coloured by the volume ratio ``J``, each panel with its own colour range.

    Parameters
    ----------
    path : str
    items : list of dict
        ``{"title": str, "surface": {"points", "volume_ratio", "shape"}}`` as
        produced by ``fem3d.SteadyState.surface`` (positions in m); ``None``
        surfaces are drawn as "no result".
    ncols : int
    title : str, optional
    """
    plt, cm, _ = _mpl()
    ncols = max(1, min(ncols, len(items)))
    nrows = -(-len(items) // ncols)
    with plt.rc_context(FIGURE_STYLE):
        fig = plt.figure(figsize=(3.9 * ncols, 3.3 * nrows + 0.6))
        for k, it in enumerate(items):
            ax = fig.add_subplot(nrows, ncols, k + 1, projection="3d")
            ax.set_title(it["title"], fontsize=9)
            surf = it.get("surface")
            if not surf:
                ax.text2D(0.3, 0.5, "no result", transform=ax.transAxes)
                ax.set_axis_off()
                continue
            shape = tuple(surf["shape"])
            P = np.asarray(surf["points"]).reshape(shape + (3,)) * 1e3
            J = np.asarray(surf["volume_ratio"]).reshape(shape)
            Jc = 0.25 * (J[1:, 1:] + J[:-1, 1:] + J[1:, :-1] + J[:-1, :-1])
            norm = _colour_range(J)
            ax.plot_surface(P[..., 0], P[..., 1], P[..., 2], facecolors=cm.viridis(norm(Jc)),
                            rstride=1, cstride=1, linewidth=0, antialiased=False, shade=False)
            span = np.ptp(P.reshape(-1, 3), axis=0).max() / 2
            centre = P.reshape(-1, 3).mean(axis=0)
            for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
                setter(c - span, c + span)
            ax.set_xlabel("x (mm)", fontsize=7, labelpad=-8)
            ax.set_ylabel("y (mm)", fontsize=7, labelpad=-8)
            ax.set_zlabel("z (mm)", fontsize=7, labelpad=-8)
            ax.tick_params(labelsize=6, pad=-2)
            ax.view_init(elev=28, azim=-55)
            bar = fig.colorbar(cm.ScalarMappable(norm=norm, cmap="viridis"), ax=ax, shrink=0.55, pad=0.12)
            bar.set_label("J", fontsize=8)
            bar.ax.tick_params(labelsize=6)
        if title:
            fig.suptitle(title)
        _save(fig, path)


def work_precision_figure(path: str, fem_curves: list[dict], model_points: list[dict], title: str | None = None,
                          floor: float | None = None) -> None:
    """Relative error in K (%) versus wall time: one curve per FEM family, one point per reduced model.

    Parameters
    ----------
    path : str
    fem_curves : list of dict
        ``{"label", "time_s": [...], "error": [...]}``, errors in percent.
    model_points : list of dict
        ``{"label", "time_s", "error"}``, the error in percent.
    title : str, optional
    floor : float, optional
        Relative uncertainty of the reference (%), drawn as a dotted line: no error below it is meaningful.
    """
    plt = _mpl()[0]
    with plt.rc_context(FIGURE_STYLE):
        fig, ax = plt.subplots(figsize=(6.0, 4.2))
        for k, c in enumerate(fem_curves):
            t, e = np.asarray(c["time_s"], float), np.asarray(c["error"], float)
            keep = e > 0
            ax.loglog(t[keep], e[keep], "o-", color=f"C{k}", label=c["label"])
        for k, p in enumerate(model_points):
            # open markers: reduced models of equal cost and error stay visible on top of each other
            ax.loglog([p["time_s"]], [max(p["error"], 1e-4)], model_style(k)[1], color=f"C{(k + len(fem_curves)) % 10}",
                      ms=8, mfc="none", mew=1.6, label=p["label"])
        if floor:
            ax.axhline(floor, color="0.4", ls=":", lw=1.0, label="uncertainty of the reference")
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel("relative error in K at the centre (%)")
        ax.legend(fontsize=7, ncol=1, loc="center left", bbox_to_anchor=(1.0, 0.5))
        if title:
            ax.set_title(title, fontsize=10)
        _save(fig, path)
