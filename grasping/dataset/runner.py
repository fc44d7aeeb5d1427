"""Resumable, deterministic dataset jobs run by a pool of worker processes.

Layout of an output folder::

    OUT/job.json                      spec, spec hash, package versions, status, content hash
    OUT/<split>/<item:06d>/...        one folder per item (a BOP scene for ``tabletop``)
    OUT/<split>/<item:06d>/item_manifest.json   sha256 of every file of the item
    OUT/camera.json, OUT/models/...   files of the whole dataset (a kind's ``root_files(spec)``)

A job holds an exclusive lock on ``OUT/.graspchain.lock`` (:func:`graspchain.io.exclusive_lock`)
from its first check of the folder to its last write, so a second job on the same folder (the
same spec or another, with or without ``--resume``) stops at once with an error naming the
holder's pid; the lock file is removed when the job ends.

Workers (processes, or Ray tasks with ``backend="ray"``) make each item's files in memory;
this process writes each item into ``OUT/<split>/.tmp-<item>-<pid>/``, fsyncs its files and
folders, renames it into place and fsyncs the split folder, so after a ``kill -9`` or a power
cut only whole items are visible. The writing runs on one background thread
(:class:`ItemWriter`), so its fsync waits overlap the making of the next item (with one worker
that is this process). ``--resume`` deletes leftover temporary folders, verifies every
finished item against its manifest (:func:`item_ok`: exactly the listed files, no symlinks, each
with its sha256; any other item is removed and made again, counted as ``repaired``) and makes
the missing ones. Items depend only on the spec and their index, so the bytes are the same for
any worker count and any interruption history; ``job.json`` records no worker count and no time.

A kind whose module defines ``root_files(spec) -> {relative path: bytes}`` (``tabletop``: the
BOP root ``camera.json`` and ``models/``) has them written after the items, each atomically
(written again on every run, also with ``--resume``); ``job.json`` lists their sha256 under
``root_files`` and ``content_sha256`` covers them.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import os
import shutil
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

import graspchain
from graspchain.config import to_mapping
from graspchain.errors import OutputError
from graspchain.io import (LOCK_NAME, TMP_PREFIX, atomic_write_files, atomic_write_json, dumps_json,
                           ensure_writable_dir, exclusive_lock, fsync_dir, read_json)
from graspchain.modelfile import sha256_bytes, sha256_file

from grasping.dataset.spec import KINDS
from grasping.backends import check_backend, imap_unordered

FORMAT = "graspchain-dataset"
FORMAT_VERSION = 2  # 2: BOP root files (camera.json, models/), stable obj_ids, full masks by default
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


def _remove(path: Path) -> None:
    """Delete a file, a symlink (not its target) or a folder tree."""
    if path.is_symlink() or not path.is_dir():
        path.unlink()
    else:
        shutil.rmtree(path)


def _write_synced(path: Path, data: bytes) -> None:
    with open(path, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())


def write_item(split_dir: Path, index: int, files: dict[str, bytes]) -> None:
    """Write ``files`` as item ``index`` atomically (temp folder, fsynced, then renamed)."""
    final = split_dir / f"{index:06d}"
    tmp = split_dir / f"{TMP_PREFIX}{index:06d}-{os.getpid()}"
    try:
        if os.path.lexists(tmp):
            _remove(tmp)
        manifest, folders = {}, {tmp}
        for rel, data in sorted(files.items()):
            path = tmp / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            folders.update(p for p in path.parents if p.is_relative_to(tmp))
            _write_synced(path, data)
            manifest[rel] = hashlib.sha256(data).hexdigest()
        _write_synced(tmp / MANIFEST, dumps_json(manifest).encode())
        for folder in sorted(folders, key=lambda p: len(p.parts), reverse=True):
            fsync_dir(folder)
        if os.path.lexists(final):  # a broken item being replaced
            _remove(final)
        os.rename(tmp, final)
        fsync_dir(split_dir)
    except OSError as exc:
        raise OutputError(f"cannot write item ({exc.strerror})", source=str(final)) from None


class ItemWriter:
    """:func:`write_item` on one background thread, one item in flight.

    ``put(index, files)`` first waits for the item before it (re-raising its error) and
    returns how many items that completed (0 or 1); ``wait()`` does the same for the last one.
    Leaving the ``with`` block waits for the item in flight.
    """

    def __init__(self, split_dir: Path):
        self.split_dir = split_dir
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="item-writer")
        self._pending: Future | None = None

    def put(self, index: int, files: dict[str, bytes]) -> int:
        done = self.wait()
        self._pending = self._pool.submit(write_item, self.split_dir, index, files)
        return done

    def wait(self) -> int:
        pending, self._pending = self._pending, None
        if pending is None:
            return 0
        pending.result()
        return 1

    def __enter__(self) -> "ItemWriter":
        return self

    def __exit__(self, *exc) -> None:
        self._pool.shutdown(wait=True)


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
    """True when ``folder`` is a folder (not a symlink) holding exactly the files its manifest
    lists (regular files, no symlinks), each with the listed sha256."""
    if folder.is_symlink() or not folder.is_dir():
        return False
    try:
        listed = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return False
    if not isinstance(listed, dict) or not all(isinstance(v, str) for v in listed.values()):
        return False
    present = set()
    for root, dirs, names in os.walk(folder):
        for name in dirs + names:
            path = Path(root, name)
            if path.is_symlink() or not (path.is_dir() or path.is_file()):
                return False
            if path.is_file():
                present.add(path.relative_to(folder).as_posix())
    if present != set(listed) | {MANIFEST}:
        return False
    try:
        return all(sha256_file(folder / rel) == digest for rel, digest in listed.items())
    except OSError:
        return False


def _check_out_dir(out: Path, spec, resume: bool, spec_path: str) -> dict | None:
    job_file = out / "job.json"
    if os.path.lexists(job_file):
        job = read_json(job_file, "job metadata")
        if not isinstance(job, dict) or job.get("format") != FORMAT:
            raise OutputError("holds a job.json that is not a graspchain dataset; choose another folder",
                              source=str(out))
        if job.get("format_version") != FORMAT_VERSION:
            raise OutputError(f"holds a dataset of format_version {_short(job.get('format_version'))} (this "
                              f"graspchain writes version {FORMAT_VERSION}); choose another folder", source=str(out))
        if job.get("spec_sha256") != spec_hash(spec):
            name = job["spec"].get("name") if isinstance(job.get("spec"), dict) else None
            raise OutputError(
                f"holds another job's data (job {_short(name)}, different spec); "
                f"nothing was changed: choose an empty folder for {spec_path}", source=str(out))
        if not resume:
            raise OutputError("already holds this job's data: pass --resume to continue or verify it",
                              source=str(out))
        return job
    if any(p.name != LOCK_NAME for p in out.iterdir()):
        raise OutputError("is not empty and holds no graspchain job: choose an empty or new folder",
                          source=str(out))
    return None


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def content_hash(split_dir: Path, n_items: int, root_files: dict[str, str] | None = None) -> str:
    """sha256 over the items' manifests in index order, then over the root files' listing
    ``{relative path: sha256}`` when there is one; each manifest holds the sha256 of every file
    of its item, and every item is verified or freshly written, so this covers the file
    contents."""
    h = hashlib.sha256()
    for i in range(n_items):
        h.update(f"{i:06d}\n".encode())
        h.update((split_dir / f"{i:06d}" / MANIFEST).read_bytes())
    if root_files is not None:
        h.update(dumps_json(root_files).encode())
    return h.hexdigest()


def write_root_files(out: Path, spec) -> dict[str, str] | None:
    """Write the kind's ``root_files(spec)`` under ``out`` (each atomically, fsynced); their
    ``{relative path: sha256}``, or None for a kind without root files."""
    module = _module(spec)
    if not hasattr(module, "root_files"):
        return None
    files = module.root_files(spec)
    atomic_write_files({out / rel: data for rel, data in files.items()})
    return {rel: hashlib.sha256(data).hexdigest() for rel, data in sorted(files.items())}


def run_job(spec, out: str | Path, *, spec_path: str = "job spec", workers: int = 1, resume: bool = False,
            progress: bool = True, backend: str = "local", address: str | None = None) -> JobResult:
    """Generate (or continue) the job ``spec`` into ``out``; see the module docstring."""
    import time

    t0 = time.perf_counter()
    out = Path(out)
    check_backend(backend, workers, address)
    ensure_writable_dir(out)
    with exclusive_lock(out / LOCK_NAME, out, "output folder"):
        _check_out_dir(out, spec, resume, spec_path)
        meta = {"format": FORMAT, "format_version": FORMAT_VERSION, "kind": spec.kind, "spec": to_mapping(spec),
                "spec_sha256": spec_hash(spec), "items": spec.items, "packages": package_versions(),
                "status": "running"}
        atomic_write_json(out / "job.json", meta)
        split_dir = out / getattr(spec, "split", "items")
        if split_dir.is_symlink() or (split_dir.exists() and not split_dir.is_dir()):
            raise OutputError("expected a folder of items here (not a file or a symlink)", source=str(split_dir))
        split_dir.mkdir(exist_ok=True)
        for leftover in split_dir.glob(f"{TMP_PREFIX}*"):
            _remove(leftover)
        pending, reused, repaired = [], 0, 0
        for i in range(spec.items):
            folder = split_dir / f"{i:06d}"
            if item_ok(folder):
                reused += 1
            else:
                repaired += os.path.lexists(folder)
                pending.append(i)
        bar = tqdm(total=spec.items, initial=reused, desc=f"{spec.kind} {spec.name}", unit="item",
                   disable=not progress)
        try:
            tasks = [(spec, i) for i in pending]
            with ItemWriter(split_dir) as writer:
                for (_, index), files in imap_unordered(make_files, tasks, workers=workers, backend=backend,
                                                        address=address, init=make_context, init_args=(spec,)):
                    bar.update(writer.put(index, files))
                bar.update(writer.wait())
        finally:
            bar.close()
        root = write_root_files(out, spec)
        digest = content_hash(split_dir, spec.items, root)
        meta.update(status="complete", content_sha256=digest)
        if root is not None:
            meta["root_files"] = root
        atomic_write_json(out / "job.json", meta)
    return JobResult(out, spec.items, len(pending), reused, repaired, digest, time.perf_counter() - t0)
