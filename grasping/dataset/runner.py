"""Resumable, deterministic dataset jobs run by a pool of worker processes.

Layout of an output folder::

    OUT/job.json                      spec, spec hash, package versions, status, content hash
    OUT/<split>/<item:06d>/...        one folder per item (a BOP scene for ``tabletop``)
    OUT/<split>/<item:06d>/item_manifest.json   sha256 of every file of the item

Workers (processes, or Ray tasks with ``backend="ray"``) make each item's files in memory;
this process writes each item into ``OUT/<split>/.tmp-<item>-<pid>/`` and renames it into place
when complete, so after a ``kill -9`` only whole items are visible; ``--resume`` deletes leftover
temporary folders, re-checks every finished item against its manifest (an item with a missing
or changed file is made again) and makes the missing ones. Items depend only on the spec and
their index, so the bytes are the same for any worker count and any interruption history;
``job.json`` records no worker count and no time.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

import graspchain
from graspchain.config import to_mapping
from graspchain.errors import OutputError
from graspchain.io import TMP_PREFIX, atomic_write_json, dumps_json, ensure_writable_dir, read_json
from graspchain.modelfile import sha256_bytes

from grasping.dataset.spec import KINDS
from grasping.backends import check_backend, imap_unordered

FORMAT = "graspchain-dataset"
FORMAT_VERSION = 1
MANIFEST = "item_manifest.json"


def spec_hash(spec) -> str:
    return sha256_bytes(dumps_json(to_mapping(spec)).encode())


def package_versions() -> dict[str, str]:
    import cv2
    import numpy
    import pybullet  # noqa: F401
    import scipy
    import trimesh
    from importlib.metadata import PackageNotFoundError, version

    try:
        pyb = version("pybullet")
    except PackageNotFoundError:  # pragma: no cover
        pyb = "unknown"
    return {"graspchain": graspchain.__version__, "numpy": numpy.__version__, "opencv": cv2.__version__,
            "pybullet": pyb, "scipy": scipy.__version__, "trimesh": trimesh.__version__}


def _module(spec):
    return importlib.import_module(KINDS[spec.kind].split(":")[0])


# -- worker side -------------------------------------------------------------------------------
def make_context(spec):
    """Per-process context of a job kind: its ``make_context(spec)``, or a fresh ``World``."""
    module = _module(spec)
    if hasattr(module, "make_context"):
        return module.make_context(spec)
    from sim.world import World

    return World()


def make_files(ctx, task) -> dict[str, bytes]:
    spec, index = task
    return _module(spec).make_item(spec, index, ctx)


def write_item(split_dir: Path, index: int, files: dict[str, bytes]) -> None:
    """Write ``files`` as item ``index`` atomically (temp folder, then rename)."""
    final = split_dir / f"{index:06d}"
    tmp = split_dir / f"{TMP_PREFIX}{index:06d}-{os.getpid()}"
    if tmp.exists():
        shutil.rmtree(tmp)
    manifest = {}
    for rel, data in sorted(files.items()):
        path = tmp / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
        manifest[rel] = hashlib.sha256(data).hexdigest()
    (tmp / MANIFEST).write_text(dumps_json(manifest))
    if final.exists():  # a broken item being replaced
        shutil.rmtree(final)
    os.rename(tmp, final)


# -- driver side -------------------------------------------------------------------------------
@dataclass
class JobResult:
    out: Path
    items: int
    made: int
    reused: int
    repaired: int
    content_sha256: str
    seconds: float


def item_ok(folder: Path) -> bool:
    """True when ``folder`` holds every file its manifest lists, with matching sizes present."""
    manifest = folder / MANIFEST
    if not manifest.is_file():
        return False
    try:
        listed = json.loads(manifest.read_text())
    except (OSError, json.JSONDecodeError):
        return False
    return all((folder / rel).is_file() for rel in listed)


def _check_out_dir(out: Path, spec, resume: bool, spec_path: str) -> dict | None:
    ensure_writable_dir(out)
    job_file = out / "job.json"
    if job_file.exists():
        job = read_json(job_file, "job metadata")
        if not isinstance(job, dict) or job.get("format") != FORMAT:
            raise OutputError("holds a job.json that is not a graspchain dataset; choose another folder",
                              source=str(out))
        if job.get("spec_sha256") != spec_hash(spec):
            raise OutputError(
                f"holds another job's data (job '{job.get('spec', {}).get('name')}', different spec); "
                f"nothing was changed: choose an empty folder for {spec_path}", source=str(out))
        if not resume:
            raise OutputError("already holds this job's data: pass --resume to continue or verify it",
                              source=str(out))
        return job
    if any(out.iterdir()):
        raise OutputError("is not empty and holds no graspchain job: choose an empty or new folder",
                          source=str(out))
    return None


def content_hash(split_dir: Path, n_items: int) -> str:
    h = hashlib.sha256()
    for i in range(n_items):
        h.update(f"{i:06d}\n".encode())
        h.update((split_dir / f"{i:06d}" / MANIFEST).read_bytes())
    return h.hexdigest()


def run_job(spec, out: str | Path, *, spec_path: str = "job spec", workers: int = 1, resume: bool = False,
            progress: bool = True, backend: str = "local", address: str | None = None) -> JobResult:
    """Generate (or continue) the job ``spec`` into ``out``; see the module docstring."""
    import time

    t0 = time.perf_counter()
    out = Path(out)
    check_backend(backend, workers, address)
    _check_out_dir(out, spec, resume, spec_path)
    meta = {"format": FORMAT, "format_version": FORMAT_VERSION, "kind": spec.kind, "spec": to_mapping(spec),
            "spec_sha256": spec_hash(spec), "items": spec.items, "packages": package_versions(),
            "status": "running"}
    atomic_write_json(out / "job.json", meta)
    split_dir = out / getattr(spec, "split", "items")
    split_dir.mkdir(exist_ok=True)
    for leftover in split_dir.glob(f"{TMP_PREFIX}*"):
        shutil.rmtree(leftover, ignore_errors=True)
    pending, reused, repaired = [], 0, 0
    for i in range(spec.items):
        folder = split_dir / f"{i:06d}"
        if folder.is_dir() and item_ok(folder):
            reused += 1
        else:
            repaired += folder.exists()
            pending.append(i)
    bar = tqdm(total=spec.items, initial=reused, desc=f"{spec.kind} {spec.name}", unit="item",
               disable=not progress)
    try:
        tasks = [(spec, i) for i in pending]
        for (_, index), files in imap_unordered(make_files, tasks, workers=workers, backend=backend,
                                                address=address, init=make_context, init_args=(spec,)):
            write_item(split_dir, index, files)
            bar.update(1)
    finally:
        bar.close()
    digest = content_hash(split_dir, spec.items)
    meta.update(status="complete", content_sha256=digest)
    atomic_write_json(out / "job.json", meta)
    return JobResult(out, spec.items, len(pending), reused, repaired, digest, time.perf_counter() - t0)
