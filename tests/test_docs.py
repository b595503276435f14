"""Every `$ gelsheets ...` command in docs/*.md runs, exits 0, and its JSON matches the doc (1e-3 rel)."""
import json
import pathlib
import re
import shlex

import pytest

from conftest import run_cli

DOCS = pathlib.Path(__file__).resolve().parent.parent / "docs"


def console_examples():
    """(file, command, shown output) for each `$ gelsheets` line in a ```console block."""
    out = []
    for path in sorted(DOCS.glob("*.md")):
        for block in re.findall(r"```console\n(.*?)```", path.read_text(), flags=re.S):
            parts = re.split(r"^\$ ", block, flags=re.M)
            for part in parts[1:]:
                command, _, shown = part.partition("\n")
                if command.startswith("gelsheets"):
                    out.append(pytest.param(command, shown, id=f"{path.name}: {command[:60]}"))
    return out


EXAMPLES = console_examples()


def test_docs_have_examples():
    assert len(EXAMPLES) >= 5


def assert_close(shown, actual, where="$"):
    # 1e-3 relative: the docs may round the numbers they show
    if isinstance(shown, dict):
        assert isinstance(actual, dict) and set(shown) == set(actual), where
        for key in shown:
            assert_close(shown[key], actual[key], f"{where}.{key}")
    elif isinstance(shown, (int, float)) and not isinstance(shown, bool):
        assert actual == pytest.approx(shown, rel=1e-3), where
    else:
        assert shown == actual, where


@pytest.mark.parametrize("command, shown", EXAMPLES)
def test_doc_command(command, shown):
    args = shlex.split(command)[1:]
    result = run_cli(*args)
    assert result.returncode == 0, result.stderr
    if shown.lstrip().startswith("{"):
        assert_close(json.loads(shown), json.loads(result.stdout))
    else:
        assert result.stdout.split() == shown.split()
