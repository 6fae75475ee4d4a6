"""The protocol loads without compiling grammars it never uses.

jsonschema imports ``rfc3987_syntax`` when installed (Jupyter's extras bring it), which compiles
38 lark grammars at import, 0.9 s at the start of every command; ``protocol.messages`` marks it
absent before jsonschema's first import (BIRS's validators take no format checker). Each check
is a fresh interpreter.
"""

from __future__ import annotations

import importlib.metadata
import json
import subprocess
import sys

import pytest


def _run(program: str) -> dict[str, object]:
    done = subprocess.run([sys.executable, "-c", program], capture_output=True, text=True, check=True)
    result: dict[str, object] = json.loads(done.stdout.splitlines()[-1])
    return result


def test_importing_the_messages_compiles_no_grammar_and_still_validates() -> None:
    result = _run(
        "import sys, json\n"
        "from birs_core.protocol import messages\n"
        "from birs_core.protocol.errors import MessageError\n"
        "try:\n"
        '    messages.decode(b\'{"v": 1, "to": 101}\', messages.GoalCommand)\n'
        "    refused = ''\n"
        "except MessageError as error:\n"
        "    refused = str(error)\n"
        "print(json.dumps({'lark': 'lark' in sys.modules, 'refused': refused}))\n"
    )
    assert result["lark"] is False
    assert "to: 101 is not of type 'string'" in str(result["refused"])


def _installed(distribution: str) -> bool:
    """Whether a package is installed (not whether it can be imported here: messages marks it absent)."""
    try:
        importlib.metadata.distribution(distribution)
    except importlib.metadata.PackageNotFoundError:
        return False
    return True


@pytest.mark.skipif(not _installed("rfc3987-syntax"), reason="rfc3987-syntax is not installed")
def test_a_process_that_imported_jsonschema_first_keeps_its_format_checks() -> None:
    result = _run(
        "import sys, json, jsonschema\n"
        "from birs_core.protocol import messages\n"
        "print(json.dumps({'iri': 'iri' in jsonschema.FormatChecker().checkers}))\n"
    )
    assert result["iri"] is True
