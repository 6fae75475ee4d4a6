"""The public test models: listed with their sources and hashes, and their absence is one message, not 130 failures."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import MANIFEST, REPO, SHARED_IFC, SHARED_MODELS, missing_models


def test_the_manifest_names_a_source_a_licence_and_a_sha256_for_every_model() -> None:
    import json

    models = json.loads(MANIFEST.read_text(encoding="utf-8"))["models"]
    assert len(models) == len(SHARED_MODELS) == len({m["file"] for m in models})
    for model in models:
        assert model["repository"].count("/") == 1 and model["path"] and model["commit"]
        assert model["licence"]
        assert len(model["sha256"]) == 64 and int(model["sha256"], 16) >= 0


def test_fetch_models_check_accepts_the_shared_folder_by_hash() -> None:
    if missing_models():
        pytest.skip(f"shared IFC models missing in {SHARED_IFC}")
    done = subprocess.run(
        ["bash", "scripts/fetch-models.sh", "--check", str(SHARED_IFC)],
        cwd=REPO, capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert f"all {len(SHARED_MODELS)} models" in done.stdout


def test_fetch_models_check_names_a_missing_and_a_corrupt_model(tmp_path: Path) -> None:
    (tmp_path / SHARED_MODELS[0]).write_text("ISO-10303-21; truncated", encoding="utf-8")
    done = subprocess.run(
        ["bash", "scripts/fetch-models.sh", "--check", str(tmp_path)],
        cwd=REPO, capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert done.returncode == 1
    assert f"wrong hash {tmp_path / SHARED_MODELS[0]}" in done.stderr
    assert f"missing  {tmp_path / SHARED_MODELS[1]}" in done.stderr


def test_without_the_models_the_session_says_so_once_and_skips_their_tests(tmp_path: Path) -> None:
    env = {**os.environ, "BIRS_SHARED_IFC": str(tmp_path)}
    env.pop("BIRS_REQUIRE_SHARED_IFC", None)
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-W", "ignore::DeprecationWarning:lark.utils",
         "tests/bim/test_ifc_io.py", "-k", "smallhouse or FZK"],
        cwd=REPO, env=env, capture_output=True, text=True, check=False,
    )  # fmt: skip
    out = done.stdout
    assert done.returncode in (0, 5), out[-2000:]  # 5: every selected test skipped
    assert out.count(f"shared IFC models: {len(SHARED_MODELS)} of {len(SHARED_MODELS)} missing") == 1
    assert "fetch-models.sh" in out
    assert "failed" not in out and "error" not in out.lower().replace("errors", "")
    assert "skipped" in out
