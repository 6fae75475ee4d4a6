"""Where a model's site file lives: beside it, the shared sample's in the checkout, else the user's data folder."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from birs_core.bim.site_file import default_site_path
from birs_core.cli.demo import site_file_note

REPO = Path(__file__).resolve().parents[2]


def test_a_model_in_a_writable_folder_keeps_its_site_file_beside_it(tmp_path: Path) -> None:
    model = tmp_path / "tour-b.ifc"
    model.write_text("", encoding="utf-8")
    assert default_site_path(model) == tmp_path / "tour-b.site.json"
    assert site_file_note(model) == f"birs: site status of tour-b.ifc: {tmp_path / 'tour-b.site.json'}"


def test_the_sample_cached_for_every_checkout_keeps_its_site_file_in_this_checkout(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setenv("HOME", str(tmp_path))
    cache = tmp_path / ".cache" / "birs"
    cache.mkdir(parents=True)
    model = cache / "sample-building-v2.ifc"
    model.write_text("", encoding="utf-8")
    site = default_site_path(model)
    assert site == REPO / ".birs" / "sample-building-v2.site.json"
    assert site.parent.is_dir()
    assert "shared by every checkout" in site_file_note(model)


@pytest.mark.skipif(
    os.geteuid() != 0 or shutil.which("setpriv") is None, reason="needs root and setpriv to act as nobody"
)
def test_a_model_in_a_read_only_folder_keeps_its_site_file_in_the_users_data_folder() -> None:
    with tempfile.TemporaryDirectory(prefix="birs-site-") as folder:  # in /tmp: nobody may enter it
        _check_read_only_fallback(Path(folder))


def _check_read_only_fallback(tmp_path: Path) -> None:
    models = tmp_path / "models"
    models.mkdir()
    (models / "tour-b.ifc").write_text("", encoding="utf-8")
    models.chmod(0o755)  # root's: nobody may read but not write
    data = tmp_path / "data"
    data.mkdir()
    data.chmod(0o777)
    tmp_path.chmod(0o755)
    site_packages = next(p for p in sys.path if p.endswith("site-packages"))
    for needed in (REPO, Path(site_packages), Path(sys.executable).resolve()):
        closed = _closed_to_others(needed)
        if closed is not None:  # e.g. a clone made in a folder from mktemp -d (mode 0700)
            pytest.skip(f"nobody cannot reach {needed}: {closed} is closed to other users")
    program = (  # -S: the venv's .pth hooks are not for nobody; the path is set by hand
        f"import sys; sys.path[:0] = [{str(REPO)!r}, {site_packages!r}]; "
        "from pathlib import Path; from birs_core.bim.site_file import default_site_path; "
        f"print(default_site_path(Path({str(models / 'tour-b.ifc')!r})))"
    )
    env = {"PATH": os.environ["PATH"], "PYTHONPATH": str(REPO), "HOME": str(data), "XDG_DATA_HOME": str(data)}
    done = subprocess.run(
        ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", sys.executable, "-S", "-c", program],
        env=env, capture_output=True, text=True, check=False, cwd=data,
    )  # fmt: skip
    if done.returncode != 0 and "Permission denied" in done.stderr:
        pytest.skip(f"nobody cannot run this interpreter: {done.stderr.strip()[-200:]}")
    assert done.returncode == 0, done.stderr
    site = Path(done.stdout.strip())
    assert site.parent == data / "birs" / "site"
    assert site.name.startswith("tour-b-") and site.name.endswith(".site.json")
    assert site.parent.is_dir()


def _closed_to_others(path: Path) -> Path | None:
    """The first folder on the way to ``path`` that other users may not pass through, if any."""
    for folder in [*reversed(path.parents), path] if path.is_dir() else reversed(path.parents):
        if not folder.stat().st_mode & 0o001:
            return folder
    return None
