"""Markdown tables and JSON rows, shared by the benchmark scripts (run as ``python benchmarks/NAME.py``)."""

import json


def print_header(*columns):
    """Print a Markdown table header with these column titles."""
    print("| " + " | ".join(columns) + " |")
    print("|" + "---|" * len(columns))


def print_row(*cells):
    """Print one Markdown table row (cells already formatted), flushed so long runs show progress."""
    print("| " + " | ".join(str(c) for c in cells) + " |", flush=True)


def write_json(path, rows):
    """Write the rows to ``path`` as JSON when a path was given (``--json``)."""
    if path:
        with open(path, "w") as fh:
            json.dump(rows, fh, indent=1)
