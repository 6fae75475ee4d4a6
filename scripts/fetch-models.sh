#!/usr/bin/env bash
# Fetch the public IFC models the tests read, and check their sha256 against tests/data/shared_models.json.
#
#   bash scripts/fetch-models.sh            # into $BIRS_SHARED_IFC, else ../shared/ifc beside the checkout
#   bash scripts/fetch-models.sh DIR        # into DIR (then run the tests with BIRS_SHARED_IFC=DIR)
#   bash scripts/fetch-models.sh --check [DIR]   # only check what is there; exit 1 if anything is missing or wrong
#
# A model already there with the right hash is not downloaded again; a file with a wrong hash is
# replaced (or, with --check, reported). Each comes from its own repository at a fixed commit.
set -euo pipefail
cd "$(dirname "$0")/.."
check=0
if [ "${1:-}" = "--check" ]; then check=1; shift; fi
dir="${1:-${BIRS_SHARED_IFC:-$(cd .. && pwd)/shared/ifc}}"
exec python3 - "$check" "$dir" <<'PY'
import hashlib, io, json, pathlib, sys, urllib.parse, urllib.request, zipfile

check, folder = sys.argv[1] == "1", pathlib.Path(sys.argv[2])
manifest = json.loads(pathlib.Path("tests/data/shared_models.json").read_text(encoding="utf-8"))

def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()

def fetch(model: dict) -> bytes:
    url = "https://github.com/{}/raw/{}/{}".format(
        model["repository"], model["commit"], urllib.parse.quote(model["path"]))
    with urllib.request.urlopen(url, timeout=120) as reply:
        data = reply.read()
    if model["path"].endswith(".ifczip"):
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            name = next(n for n in archive.namelist() if n.lower().endswith(".ifc"))
            data = archive.read(name)
    return data

bad = []
for model in manifest["models"]:
    path = folder / model["file"]
    if path.is_file() and sha256(path.read_bytes()) == model["sha256"]:
        print(f"ok       {model['file']}")
        continue
    if check:
        bad.append(f"{'wrong hash' if path.exists() else 'missing':8} {path}")
        continue
    try:
        data = fetch(model)
    except (OSError, StopIteration, zipfile.BadZipFile) as exc:
        bad.append(f"failed   {model['file']} from {model['repository']}: {exc}")
        continue
    if sha256(data) != model["sha256"]:
        bad.append(f"mismatch {model['file']}: sha256 {sha256(data)}, expected {model['sha256']}")
        continue
    folder.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".part")
    tmp.write_bytes(data)
    tmp.replace(path)
    print(f"fetched  {model['file']} ({model['licence']})")
for line in bad:
    print(line, file=sys.stderr)
if bad:
    print(f"fetch-models: {len(bad)} of {len(manifest['models'])} models missing or wrong in {folder}", file=sys.stderr)
    sys.exit(1)
print(f"fetch-models: all {len(manifest['models'])} models in {folder}")
PY
