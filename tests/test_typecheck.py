"""The public model API type-checks with pyright (basic mode; scope in pyrightconfig.json)."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _pyright():
    here = os.path.join(os.path.dirname(sys.executable), "pyright")
    return here if os.path.exists(here) else shutil.which("pyright")


@pytest.mark.slow
@pytest.mark.skipif(_pyright() is None, reason="pyright is not installed (pip install pyright)")
def test_public_model_api_type_checks():
    out = subprocess.run([_pyright(), "-p", os.path.join(ROOT, "pyrightconfig.json"), "--outputjson"],
                         cwd=ROOT, capture_output=True, text=True, timeout=600)
    report = json.loads(out.stdout)
    errors = [f"{d['file']}:{d['range']['start']['line'] + 1}: {d['message']}"
              for d in report["generalDiagnostics"] if d["severity"] == "error"]
    assert not errors, "\n".join(errors[:20])
