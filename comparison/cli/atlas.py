"""``gelsheets atlas``: stable-shape maps, critical values against every reduced threshold, the scaling test."""

import argparse

from .common import SWEEP_FLAGS, add_sweep_command, as_options

__all__ = ["add_atlas", "run_atlas", "atlas_summary", "atlas_text"]

#: Mirrors the names of :func:`comparison.atlas.atlas_maps`, so that the parser loads no finite-element code.
_MAPS = ("ar-1e5", "hl-1e5", "ar-1e7", "hl-1e7", "fibre-T", "fibre-B", "fibre-TB", "hl-disk-1e7", "ar-ellipse-1e7")


def add_atlas(subparsers) -> argparse.ArgumentParser:
    """Register ``gelsheets atlas`` on ``subparsers``."""
    p = add_sweep_command(
        subparsers, "atlas", help="maps of the stable shape, 3D critical values against every reduced threshold, "
                                  "scaling test",
        description="Compute (or read from the cache) the stable-shape maps (alpha x aspect ratio and alpha x h/L "
                    "for G_b 1e5 and 1e7, alpha x gamma for the fibre architectures), the 3D critical alpha at "
                    "stations of each map, the branch diagrams of the paper's square and the scaling test of "
                    "(3.14)/(3.15); write DIR/atlas.json, DIR/tables/ and DIR/figures/.",
        quick_help="8 elements per side, 4 x 3 coarse cells refined once, few stations (7 min 42 s on 2 cores, "
                   "measured from an empty cache)",
        out="gelsheets-atlas", subset=("--map", "maps", f"restrict to this map (repeatable): {', '.join(_MAPS)}"))
    p.set_defaults(run=run_atlas, text=atlas_text)
    return p


def run_atlas(args: argparse.Namespace) -> dict:
    """Result of ``gelsheets atlas`` as a dict (the atlas itself is on disk)."""
    from platetheory.errors import ParameterError

    for name in args.maps or ():
        if name not in _MAPS:
            raise ParameterError("--map", name, f"one of {', '.join(_MAPS)}")
    from ..atlas import build_atlas

    with as_options({**SWEEP_FLAGS, "maps": "--map"}):
        r = build_atlas(args.out, quick=args.quick, jobs=args.jobs, scheduler=args.scheduler,
                        cache_dir=args.cache_dir, maps=args.maps)
    return atlas_summary(r, args.out)


def atlas_summary(r, out: str) -> dict:
    """The command's result, plain data (for ``--json`` and :func:`atlas_text`), of an
    :class:`~comparison.atlas.AtlasResult` written to ``out``."""
    from .. import rows
    from ..atlas import headline_rows, stable_state_counts

    return {"out": out, "files": r.files, "solves": r.solves, "wall_time_s": r.wall_time_s,
            "critical": rows.to_dicts(headline_rows(r.critical)), "scaling": [f.to_dict() for f in r.scaling],
            "stable_states": stable_state_counts(r.maps)}


def atlas_text(r: dict) -> str:
    """Human-readable form of a :func:`run_atlas` result."""
    lines = [f"atlas written to {r['out']}: {len(r['files'])} files; {r['solves']} tasks solved "
             f"(the rest from the cache); {r['wall_time_s']:.1f} s"]
    for row in r["critical"]:
        reduced = "no root" if row["reduced"] is None else f"{row['reduced']:.4f} ({100 * row['rel_diff']:+.1f} %)"
        lines.append(f"{row['family']:<16} {row['station']:<22} 3D {row['mode_class']} {row['fem']:.4f} "
                     f"+- {row['fem_error']:.1g}  {row['prediction']:<24} {reduced}")
    for name, n in r["stable_states"].items():
        lines.append(f"stable states  {name}: {n['one']} cells with one, {n['several']} with two or more, "
                     f"{n['none']} with none (each cell's states and energies: atlas.json, cells)")
    for f in r["scaling"]:
        extra = ", with unfolded" if f["includes_unfolded"] else ""
        lines.append(f"scaling     kappa_bar = C eps^2 ({f['variable']}{extra}): "
                     f"C = {f['constant']:.4f} +- {f['spread']:.4f} over {f['points']} points "
                     f"({100 * f['vs_printed']:+.1f} % vs 1.2141, {100 * f['vs_ritz']:+.1f} % vs 32/27)")
    return "\n".join(lines)
