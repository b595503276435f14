"""Row I/O: lists of flat dicts as CSV, JSON, Markdown and HTML tables.

The disagreement tables (:mod:`comparison.tables`), the audit
(:mod:`comparison.audit`) and the report share these writers. Files are
written atomically (:func:`platetheory.files.atomic_write_text`).
"""

from collections.abc import Sequence
import csv
import html
import io
import json

from platetheory.curvature import FLAT_TOLERANCE
from platetheory.files import atomic_write_text

__all__ = ["write_csv", "read_csv", "write_json", "to_markdown", "to_html"]


def _columns(rows, columns):
    if columns is not None:
        return list(columns)
    out = []
    for row in rows:
        out.extend(key for key in row if key not in out)
    return out


def _csv_cell(value):
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (dict, list, tuple)):
        return json.dumps(value, sort_keys=True, allow_nan=False)
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _parse_cell(text):
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    if text[0] in "{[":
        try:
            return json.loads(text)
        except ValueError:
            return text
    try:
        return float(text)
    except ValueError:
        return text


def write_csv(rows: list[dict], path: str, columns: Sequence[str] | None = None) -> None:
    """Write rows as CSV, atomically (:func:`atomic_write_text`).

    Cells: numbers in full precision (``repr``), ``None`` empty, booleans
    ``true``/``false``, dicts and lists as JSON, so :func:`read_csv` gives the
    rows back. Columns default to the union of the rows' keys in first-seen order.
    """
    cols = _columns(rows, columns)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(cols)
    for row in rows:
        writer.writerow([_csv_cell(row.get(col)) for col in cols])
    atomic_write_text(path, buf.getvalue())


def read_csv(path: str) -> list[dict]:
    """Read a CSV written by :func:`write_csv` back into rows (cells decoded as written)."""
    with open(path, encoding="utf-8", newline="") as f:
        return [{key: _parse_cell(value) for key, value in row.items()} for row in csv.DictReader(f)]


def write_json(rows: list[dict], path: str) -> None:
    """Write rows as a JSON array, atomically; non-finite numbers are an error (strict JSON)."""
    atomic_write_text(path, json.dumps(list(rows), indent=1, allow_nan=False) + "\n")


def _display(value, column):
    if value is None:
        return ""
    if isinstance(value, bool):
        return "yes" if value else ""
    if isinstance(value, float):
        return f"{100 * value:+.1f} %" if column == "rel_diff" else f"{value:.5g}"
    if isinstance(value, dict):
        return ", ".join(f"{k}={_display(v, k)}" for k, v in value.items())
    return str(value)


def _flag_row(row):
    return bool(row.get("flag"))


def _caption(rows):
    tolerances = sorted({row["tolerance"] for row in rows if row.get("tolerance") is not None})
    if not tolerances:
        return ""
    return ("flag: |rel_diff| > tolerance " + ", ".join(f"{100 * t:g} %" for t in tolerances)
            + f"; rel_diff = (reduced - fem)/|fem|; a FEM curvature with |kappa| L2 <= {FLAT_TOLERANCE:g} is flat "
              "and compared absolutely (no rel_diff)")


def to_markdown(rows, columns=None, flagged=_flag_row):
    """A Markdown (pipe) table of the rows; flagged rows' values in bold.

    Parameters
    ----------
    rows : list of dict
    columns : sequence of str, optional
        Defaults to the union of the rows' keys.
    flagged : callable, optional
        ``row -> bool``; default: the row's ``flag``.

    Examples
    --------
    >>> print(to_markdown([{"model": "a|b", "rel_diff": 0.25, "flag": True, "tolerance": 0.1}]))
    ... # doctest: +NORMALIZE_WHITESPACE
    flag: |rel_diff| > tolerance 10 %; rel_diff = (reduced - fem)/|fem|;
    a FEM curvature with |kappa| L2 <= 0.001 is flat and compared absolutely (no rel_diff)
    <BLANKLINE>
    | model | rel_diff | flag | tolerance |
    | --- | --- | --- | --- |
    | **a\\|b** | **+25.0 %** | **yes** | **0.1** |
    """
    cols = _columns(rows, columns)

    def cell(text, bold):
        text = " ".join(text.split()).replace("|", "\\|")
        return f"**{text}**" if bold and text else text

    lines = ["| " + " | ".join(cell(c, False) for c in cols) + " |", "| " + " | ".join("---" for _ in cols) + " |"]
    for row in rows:
        bold = flagged(row)
        lines.append("| " + " | ".join(cell(_display(row.get(c), c), bold) for c in cols) + " |")
    caption = _caption(rows)
    return (caption + "\n\n" if caption else "") + "\n".join(lines)


def to_html(rows, columns=None, flagged=_flag_row, css_class="gelsheets-table"):
    """An HTML ``<table>`` fragment; the cells of flagged rows carry ``class="flagged"``.

    Every text is escaped (:func:`html.escape`, quotes included).

    Examples
    --------
    >>> print(to_html([{"note": "<b>&"}]))
    <table class="gelsheets-table">
    <thead><tr><th>note</th></tr></thead>
    <tbody>
    <tr><td>&lt;b&gt;&amp;</td></tr>
    </tbody>
    </table>
    """
    cols = _columns(rows, columns)
    out = [f'<table class="{html.escape(css_class)}">']
    caption = _caption(rows)
    if caption:
        out.append(f"<caption>{html.escape(caption)}</caption>")
    out.append("<thead><tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in cols) + "</tr></thead>")
    out.append("<tbody>")
    for row in rows:
        attr = ' class="flagged"' if flagged(row) else ""
        out.append("<tr>" + "".join(f"<td{attr}>{html.escape(_display(row.get(c), c))}</td>" for c in cols)
                   + "</tr>")
    out.append("</tbody>")
    out.append("</table>")
    return "\n".join(out)
