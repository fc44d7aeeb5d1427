"""Atomic file writes, checked reads and output-folder locks.

Everything graspchain writes goes to a temporary name in the target folder first and is then
renamed over the target (``os.replace``), so a crash or ``kill -9`` never leaves a partial file
visible under the final name. A symlink is resolved and its target written (the link stays);
a folder, device, FIFO or socket is refused, never replaced. New files get the umask's mode
(``0o666 & ~umask``), replaced files keep theirs. :func:`atomic_write_files` writes several
outputs so that a failure leaves none of them changed.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import stat
import tempfile
from pathlib import Path
from typing import Any, Iterator, Mapping

from graspchain.errors import InputError, OutputError

TMP_PREFIX = ".tmp-"
LOCK_NAME = ".graspchain.lock"


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _target(path: Path) -> tuple[Path, int]:
    """``(the regular file a write to path lands on, its mode)``; symlinks resolved, other nodes refused."""
    real = Path(os.path.realpath(path))
    try:
        st = os.stat(real)
    except FileNotFoundError:
        return real, 0o666 & ~_umask()
    except OSError as exc:
        raise OutputError(f"cannot write output ({exc.strerror})", source=str(path)) from None
    if stat.S_ISDIR(st.st_mode):
        raise OutputError("is a folder (expected a file name)", source=str(path))
    if not stat.S_ISREG(st.st_mode):
        raise OutputError("is a device, FIFO or socket (expected a regular file or a new name); nothing written",
                          source=str(path))
    return real, stat.S_IMODE(st.st_mode)


def fsync_dir(folder: str | os.PathLike) -> None:
    """Flush ``folder``'s entries (new names, renames) to disk."""
    fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def atomic_write_files(outputs: Mapping[str | os.PathLike, bytes], *, sync: bool = True) -> list[Path]:
    """Write every ``path -> bytes`` of ``outputs``, all or none: each goes to a temp file in its
    folder (fsynced) first, and only when all are staged are they renamed into place (and the
    folder fsynced). ``sync=False`` skips both fsyncs, for derived files a reader checks itself
    (after a power cut such a file may be empty or missing; a crash of the process still never
    leaves a partial file visible).

    Raises :class:`OutputError` naming the path as given (never the temp file).
    """
    staged: list[tuple[Path, str, Path]] = []  # (given path, temp name, final name)
    try:
        for given, data in outputs.items():
            given = Path(given)
            real, mode = _target(given)
            try:
                real.parent.mkdir(parents=True, exist_ok=True)
                fd, tmp = tempfile.mkstemp(prefix=TMP_PREFIX, suffix=real.suffix, dir=real.parent)
            except OSError as exc:
                raise OutputError(f"cannot write output ({exc.strerror})", source=str(given)) from None
            staged.append((given, tmp, real))
            try:
                with os.fdopen(fd, "wb") as fh:
                    os.fchmod(fh.fileno(), mode)
                    fh.write(data)
                    if sync:
                        fh.flush()
                        os.fsync(fh.fileno())
            except OSError as exc:
                raise OutputError(f"cannot write output ({exc.strerror})", source=str(given)) from None
        for given, tmp, real in staged:
            try:
                os.replace(tmp, real)
                if sync:
                    fsync_dir(real.parent)
            except OSError as exc:
                raise OutputError(f"cannot write output ({exc.strerror})", source=str(given)) from None
    finally:
        for _, tmp, _ in staged:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
    return [real for _, _, real in staged]


def atomic_write_bytes(path: str | os.PathLike, data: bytes, *, sync: bool = True) -> Path:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_write_files`)."""
    return atomic_write_files({path: data}, sync=sync)[0]


def atomic_write_text(path: str | os.PathLike, text: str, *, sync: bool = True) -> Path:
    return atomic_write_bytes(path, text.encode("utf-8"), sync=sync)


def dumps_json(obj: Any) -> str:
    """Canonical JSON text (sorted keys, 2-space indent, trailing newline): stable bytes."""
    return json.dumps(obj, indent=2, sort_keys=True, allow_nan=False) + "\n"


def atomic_write_json(path: str | os.PathLike, obj: Any) -> Path:
    return atomic_write_text(path, dumps_json(obj))


def read_json(path: str | os.PathLike, what: str = "JSON file") -> Any:
    """Read a JSON file; raise :class:`InputError` naming the file on any problem (missing, not a
    regular file, unreadable, empty, not UTF-8, invalid, nested too deeply, an integer too long).

    ``NaN`` and ``Infinity`` are parsed as floats: callers check the values they use.
    """
    path = Path(path)
    try:
        is_file = stat.S_ISREG(os.stat(path).st_mode)
    except FileNotFoundError:
        raise InputError(f"{what} not found (expected an existing file)", source=str(path)) from None
    except OSError as exc:
        raise InputError(f"cannot read {what} ({exc.strerror})", source=str(path)) from None
    if not is_file:
        raise InputError(f"{what} is not a regular file (expected a JSON file)", source=str(path))
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot read {what} ({exc.strerror})", source=str(path)) from None
    except UnicodeDecodeError:
        raise InputError(f"{what} is not UTF-8 text (expected a JSON document)", source=str(path)) from None
    if not text.strip():
        raise InputError(f"{what} is empty (expected a JSON document)", source=str(path))
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(
            f"{what} is not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})",
            source=str(path),
        ) from None
    except RecursionError:
        raise InputError(f"{what} nests arrays/objects too deeply (expected at most a few hundred levels)",
                         source=str(path)) from None
    except ValueError as exc:  # an integer of more than 4300 digits
        raise InputError(f"{what} holds a number that cannot be read ({exc})", source=str(path)) from None


def ensure_writable_dir(path: str | os.PathLike) -> Path:
    """Create ``path`` if needed and check that files can be written there."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputError("output path exists and is not a folder", source=str(path))
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create output folder ({exc.strerror})", source=str(path)) from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise OutputError("output folder is not writable", source=str(path))
    return path


@contextlib.contextmanager
def exclusive_lock(lock_file: str | os.PathLike, target: str | os.PathLike, what: str) -> Iterator[None]:
    """Hold an exclusive ``fcntl`` lock on ``lock_file`` (created, holding our pid) for the block.

    If another process holds it, raise :class:`OutputError` naming ``target`` (the folder or file
    the lock guards, a ``what``) and the holder's pid.
    The kernel drops the lock when its holder dies (even by ``kill -9``), so a stale file never
    blocks; the file is removed on release.
    """
    lock_file = Path(lock_file)
    while True:
        try:
            fd = os.open(lock_file, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise OutputError(f"cannot create the lock file ({exc.strerror})", source=str(lock_file)) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "unknown"
            os.close(fd)
            raise OutputError(f"is in use by another graspchain process (pid {holder}, lock {lock_file.name}); "
                              f"wait for it to finish or choose another {what}", source=str(target)) from None
        try:  # the holder before us may have removed the file after we opened it: lock the file now there
            same = os.path.samestat(os.fstat(fd), os.stat(lock_file))
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(lock_file)
        os.close(fd)


def clean_temp_files(folder: str | os.PathLike) -> int:
    """Remove temporary files left by an interrupted writer under ``folder``; return the count."""
    count = 0
    for tmp in Path(folder).rglob(f"{TMP_PREFIX}*"):
        if tmp.is_file():
            tmp.unlink()
            count += 1
    return count


class TrialLog:
    """An append-only JSONL file: :meth:`read` parses it (dropping a torn last line),
    :meth:`append` adds one record and flushes it to disk."""

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)

    def exists(self) -> bool:
        return self.path.is_file() and self.path.stat().st_size > 0

    def read(self) -> list[dict]:
        if not self.path.is_file():
            raise InputError("trial log not found (expected an existing .jsonl file)", source=str(self.path))
        lines = self.path.read_text(encoding="utf-8").splitlines()
        out = []
        for i, line in enumerate(lines):
            if not line.strip():
                continue
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                if i == len(lines) - 1:  # torn by a crash: drop it and rewrite the file without it
                    atomic_write_text(self.path, "".join(json.dumps(r, sort_keys=True) + "\n" for r in out))
                    break
                raise InputError(f"line {i + 1}: expected a JSON object per line", source=str(self.path)) from None
            if not isinstance(rec, dict) or "event" not in rec:
                raise InputError(f"line {i + 1}: expected an object with an 'event' key", source=str(self.path))
            out.append(rec)
        return out

    def start(self, record: dict) -> None:
        atomic_write_text(self.path, json.dumps(record, sort_keys=True, allow_nan=False) + "\n")

    def append(self, record: dict) -> None:
        with open(self.path, "a", encoding="utf-8") as fh:
            fh.write(json.dumps(record, sort_keys=True, allow_nan=False) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
