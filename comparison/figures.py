"""Publication-quality figures of the report (matplotlib, Agg backend, PNG).

Each function takes plain data (lists and dicts, SI units) and writes one PNG
atomically; none of them solves anything.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib import cm, colors  # noqa: E402
import numpy as np  # noqa: E402

from platetheory.files import atomic_path  # noqa: E402

__all__ = ["curve_figure", "shape_gallery", "work_precision_figure", "FIGURE_STYLE"]

FIGURE_STYLE = {
    "figure.dpi": 110, "savefig.dpi": 150, "font.size": 10, "axes.grid": True, "grid.alpha": 0.3,
    "axes.spines.top": False, "axes.spines.right": False, "legend.frameon": True, "legend.framealpha": 0.85,
    "legend.edgecolor": "none",
}


def _save(fig, path):
    """Write ``fig`` to ``path`` atomically, so no partial PNG is ever left."""
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format="png", bbox_inches="tight")
    finally:
        plt.close(fig)


def curve_figure(path, panels, title=None):
    """Curves versus a parameter, one panel per entry of ``panels``.

    Parameters
    ----------
    path : str
    panels : list of dict
        ``{"xlabel", "ylabel", "series": [...], "logy": bool, "ylim": (lo, hi), "title"}``
        (the last three optional); each series is
        ``{"label", "x", "y", "kind"}`` with ``kind`` "fem" (markers; filled
        where ``"stable"`` is True, open where False), "model" (line) or
        "reference" (dashed line).
    title : str, optional
    """
    with plt.rc_context(FIGURE_STYLE):
        fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 3.8), squeeze=False)
        for ax, panel in zip(axes[0], panels):
            for k, s in enumerate(panel["series"]):
                color = s.get("color", f"C{k % 10}")
                x, y = np.asarray(s["x"], float), np.asarray(s["y"], float)
                if s["kind"] == "fem":
                    stable = np.asarray(s.get("stable", [True] * len(x)), dtype=object)
                    filled = np.array([v is not False for v in stable])
                    ax.plot(x, y, s.get("line", "-"), color=color, lw=1.0, alpha=0.6)
                    ax.plot(x[filled], y[filled], s.get("marker", "o"), color=color, label=s["label"])
                    if (~filled).any():
                        ax.plot(x[~filled], y[~filled], s.get("marker", "o"), mfc="white", color=color,
                                label=f"{s['label']} (unstable)")
                else:
                    ax.plot(x, y, "--" if s["kind"] == "reference" else "-", color=color, lw=1.4,
                            label=s["label"])
            ax.set_xlabel(panel["xlabel"])
            ax.set_ylabel(panel["ylabel"])
            if panel.get("logy"):
                ax.set_yscale("log")
            if panel.get("ylim"):
                ax.set_ylim(*panel["ylim"])
            if panel.get("title"):
                ax.set_title(panel["title"], fontsize=10)
            ax.legend(fontsize=8)
        if title:
            fig.suptitle(title)
        fig.tight_layout()
        _save(fig, path)


def shape_gallery(path, items, ncols=3, title=None):
    """Deformed top faces coloured by the volume ratio ``J``, as in the paper's figures.

    Parameters
    ----------
    path : str
    items : list of dict
        ``{"title": str, "surface": {"points", "volume_ratio", "shape"}}`` as
        produced by ``fem3d.SteadyState.surface`` (positions in m); ``None``
        surfaces are drawn as "no result".
    ncols : int
    """
    js = [np.asarray(it["surface"]["volume_ratio"]) for it in items if it.get("surface")]
    norm = colors.Normalize(min(j.min() for j in js), max(j.max() for j in js)) if js else None
    nrows = -(-len(items) // ncols)
    with plt.rc_context(FIGURE_STYLE):
        fig = plt.figure(figsize=(3.4 * ncols, 3.0 * nrows + 0.6))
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
        if norm is not None:
            sm = cm.ScalarMappable(norm=norm, cmap="viridis")
            fig.colorbar(sm, ax=fig.axes, shrink=0.6, label="volume ratio J")
        if title:
            fig.suptitle(title)
        _save(fig, path)


def work_precision_figure(path, fem_curves, model_points, title=None):
    """Relative error in K versus wall time: one curve per FEM family, one point per reduced model.

    Parameters
    ----------
    path : str
    fem_curves : list of dict
        ``{"label", "time_s": [...], "error": [...]}``.
    model_points : list of dict
        ``{"label", "time_s", "error"}``.
    """
    with plt.rc_context(FIGURE_STYLE):
        fig, ax = plt.subplots(figsize=(6.0, 4.2))
        for k, c in enumerate(fem_curves):
            t, e = np.asarray(c["time_s"], float), np.asarray(c["error"], float)
            keep = e > 0
            ax.loglog(t[keep], e[keep], "o-", color=f"C{k}", label=c["label"])
        for k, p in enumerate(model_points):
            ax.loglog([p["time_s"]], [max(p["error"], 1e-6)], "s", color=f"C{(k + len(fem_curves)) % 10}",
                      ms=7, label=p["label"])
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel("relative error in K at the centre")
        ax.legend(fontsize=7, ncol=1, loc="center left", bbox_to_anchor=(1.0, 0.5))
        if title:
            ax.set_title(title, fontsize=10)
        _save(fig, path)
