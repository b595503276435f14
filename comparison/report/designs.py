"""The report's design section: every design of ``DIR/designs/*.json`` (``gelsheets design --json``) in one table.

A design is minutes of 3D work, so the report does not run any: it reads what ``gelsheets design ...
--json > DIR/designs/NAME.json`` wrote, as it reads an atlas from ``DIR/atlas``, and says how to add one
when there is none.
"""

from dataclasses import dataclass
import glob
import json
import os

from ..inverse.problem import matched_text
from .context import Section
from .markup import code, paragraph, with_percent

__all__ = ["DesignRow", "design_rows", "designs_section", "DESIGN_DIRECTORY"]

DESIGN_DIRECTORY = "designs"
"""Where, inside the report's directory, the section looks for ``gelsheets design --json`` outputs."""


@dataclass(frozen=True)
class DesignRow:
    """One design: target, reduced and 3D designs, what the 3D model takes there, and what it cost.

    Curvatures in 1/m; ``achieved`` lists the matched curvatures with their bars; ``margin`` is the
    relative distance from the 3D threshold (empty where there is none or it was not searched).
    """

    name: str
    base: str
    target: str
    reduced: str
    design: str
    achieved: str
    met: bool
    stable: bool
    self_contact: bool
    margin: float | None
    margin_note: str
    steps: int
    dofs: int
    wall_time_s: float


def _values(values: dict) -> str:
    return ", ".join(f"{k} {v:.6g}" for k, v in values.items())


def _row(name: str, r: dict) -> DesignRow:
    t, last, margin = r["target"], r["steps"][-1], r["margin"]
    direction = t["direction"] if isinstance(t["direction"], str) else f"{t['direction']:g} deg"
    target = f"{t['kappa_1']:g}" + ("" if t["kappa_2"] is None else f" / {t['kappa_2']:g}") + f" along {direction}"
    achieved = matched_text(r["matched"], r["kappa"], r["kappa_error"])
    if margin is None:
        note = "not searched"
    elif margin["margin"] is None:
        note = "none: the fibres choose the roll"
    elif margin["critical"] is None:
        lo, hi = margin["searched"]
        note = f"no crossing of the symmetric branch in {margin['parameter']} {lo:.4g}-{hi:.4g}: at least this"
    else:
        note = f"{margin['parameter']} {margin['critical']:.5g} +- {margin['error']:.2g} (3D critical point)"
    return DesignRow(name, os.path.basename(str(r["scene"])), target,
                     f"{_values(r['reduced']['values'])} ({r['reduced']['model']})", _values(r["values"]), achieved,
                     bool(r["met"]), bool(r["stable"]), bool(r["self_contact"]),
                     None if margin is None else margin["margin"], note, len(r["steps"]), int(last["dofs"]),
                     float(r["wall_time_s"]))


def design_rows(directory: str) -> tuple[list, list]:
    """``(rows, unreadable)``: a :class:`DesignRow` per readable ``*.json`` of ``directory`` (sorted by name), and
    ``(file, reason)`` for each that is not a ``gelsheets design --json`` output."""
    rows, unreadable = [], []
    for path in sorted(glob.glob(os.path.join(directory, "*.json"))):
        name = os.path.splitext(os.path.basename(path))[0]
        try:
            with open(path, encoding="utf-8") as f:
                rows.append(_row(name, json.load(f)))
        except (OSError, ValueError, KeyError, TypeError, IndexError) as exc:
            unreadable.append((os.path.basename(path), f"{type(exc).__name__}: {exc}"))
    return rows, unreadable


def designs_section(context) -> Section:
    """The designs of ``out/designs`` (a table, also written to tables/designs.csv), or how to add them."""
    from .. import rows as row_io

    directory = os.path.join(context.out, DESIGN_DIRECTORY)
    rows, unreadable = design_rows(directory)
    how = paragraph("A design is added to the next report by", code(f"gelsheets design BASE_SCENE --kappa-1 K1 "
                    f"[...] --json > {os.path.join(directory, 'NAME.json')}"), "(its curvature target, free "
                    "variables and bounds as on the design page of the documentation).")
    skipped = "".join(paragraph(f"{name} is left out: not a gelsheets design --json output ({reason}).")
                      for name, reason in unreadable)
    if not rows:
        return Section("Designs: target curvatures and the plates that take them",
                       paragraph("No designs in this report.") + how + skipped, "designs")
    context.write_rows("designs.csv", rows, "every design of the Designs section: target, reduced and 3D designs, "
                       "the 3D curvatures with their bars, stability, self-contact, margin from the 3D threshold, "
                       "3D steps, DOFs and run time.")
    text = paragraph("Each design sets the free variables of its base scene so that the 3D steady state takes the "
                     "target within the design's tolerance, error bar included: the reduced design first, then "
                     "Gauss-Newton steps on 3D solves with adjoint sensitivities (steps: 3D solves). achieved: the "
                     "curvatures matched (along/across the target's direction and the twist between them on a plate "
                     "with a preferred direction, else the principal ones), 1/m. margin: relative distance of the "
                     "design from the 3D threshold along its most sensitive free variable, in percent. Shaded: the "
                     "target is not met, or the design is unstable or touches itself.")
    table = row_io.to_html(with_percent(rows, ("margin",)),
                           flagged=lambda r: not (r.met and r.stable and not r.self_contact))
    return Section("Designs: target curvatures and the plates that take them", text + table + how + skipped,
                   "designs")
