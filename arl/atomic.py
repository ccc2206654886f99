"""Files that appear under their final name only when complete.

A file is written to a hidden temporary beside it (``.NAME.tmp``, same folder and so
same file system), synced to disk and renamed over the final name, which is atomic: a
killed run leaves at most a temporary, never a truncated shard, manifest, encoder or
feature cache under the real name, so that "the file exists" can mean "it is done"
(arl-collect resumes on that, the feature cache trusts it).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import Iterator


class WriteError(OSError):
    """A file could not be written; the message names it and says why."""


def temporary_of(path: Path) -> Path:
    return path.with_name(f".{path.name}.tmp")


def _sync_folder(folder: Path) -> None:
    """Makes the rename itself durable (a power cut after it keeps the new name)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return  # a folder that cannot be opened for reading: the rename stands, unsynced
    try:
        os.fsync(fd)
    except OSError:
        pass  # some file systems cannot sync a folder; the rename stands all the same
    finally:
        os.close(fd)


def _discard(tmp: Path) -> None:
    try:
        tmp.unlink(missing_ok=True)
    except OSError:
        pass  # the folder itself is unusable: nothing was written there


@contextlib.contextmanager
def atomic_path(path: str | Path, what: str = "", error: type[Exception] = WriteError) -> Iterator[Path]:
    """The temporary path to write ``path``'s content to; on leaving the block it is
    synced and renamed to ``path``. Any failure removes it, and an ``OSError`` becomes
    one line ``PATH: cannot write [what] (reason)`` of the ``error`` class."""
    path = Path(path)
    tmp = temporary_of(path)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
        _sync_folder(path.parent)
    except OSError as exc:
        _discard(tmp)
        raise error(f"{path}: cannot write{' ' + what if what else ''} ({exc.strerror or exc})") from None
    except BaseException:
        _discard(tmp)
        raise


def write_bytes(path: str | Path, data: bytes, **kw) -> None:
    with atomic_path(path, **kw) as tmp:
        tmp.write_bytes(data)


def save_torch(obj, path: str | Path, **kw) -> None:
    """``torch.save`` through a Python file, whose failed writes are ``OSError``s (ENOSPC,
    EIO): given a path, torch writes in C++ and reports them as a bare RuntimeError."""
    import torch  # lazy: torch, for the callers that save tensors only

    with atomic_path(path, **kw) as tmp, open(tmp, "wb") as fh:
        try:
            torch.save(obj, fh)
        except RuntimeError as exc:
            cause = exc.__context__
            while cause is not None and not isinstance(cause, OSError):
                cause = cause.__context__
            if cause is None:
                raise
            raise cause from None


def check_writable(folder: str | Path, what: str = "files") -> None:
    """Creates ``folder`` if need be and writes (then removes) a file in it, so that a
    stage that will write there later fails now, with one line, not after hours of work."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(dir=folder, prefix=".write-test-")
        os.close(fd)
        os.unlink(name)
    except OSError as exc:
        raise WriteError(f"{folder}: cannot write {what} there ({exc.strerror or exc})") from None


LOCK_NAME = ".lock"


def _holder(fd: int) -> str:
    """The pid the holder of a lock wrote into it (it writes just after locking)."""
    for _ in range(20):
        pid = os.pread(fd, 32, 0).decode(errors="replace").strip()
        if pid:
            return pid
        time.sleep(0.01)
    return "?"


def holder(folder: str | Path) -> str | None:
    """The pid of the writer that holds ``folder`` (``exclusive``), or None: a run that
    comes second checks it before it writes even its run-folder files."""
    import fcntl  # lazy: POSIX only

    try:
        fd = os.open(Path(folder) / LOCK_NAME, os.O_RDONLY)
    except OSError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return _holder(fd)
    finally:
        os.close(fd)  # closing releases a shared lock taken here
    return None


@contextlib.contextmanager
def exclusive(folder: str | Path, who: str, error: type[Exception] = WriteError) -> Iterator[None]:
    """Holds ``folder`` for one writer: a second one gets one line naming the first's pid.

    An advisory lock on ``folder/.lock`` (which holds the pid), taken without waiting and
    released by the kernel however the holder ends, kill -9 included, so that a stale
    lock never blocks a resumed run. The file goes on leaving; a writer that opened it
    just before then locks a removed file, sees so and takes the new one."""
    import fcntl  # lazy: POSIX only

    path = Path(folder) / LOCK_NAME
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise error(f"{path}: cannot write the lock file ({exc.strerror or exc})") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder(fd)
            os.close(fd)
            raise error(f"{folder}: {who} (pid {holder}) is writing here; wait for it to end, "
                        f"or use another folder") from None
        try:
            if os.stat(path).st_ino == os.fstat(fd).st_ino:
                break
        except FileNotFoundError:
            pass
        os.close(fd)
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        path.unlink(missing_ok=True)
        os.close(fd)


def copy_file(src: str | Path, dst: str | Path, **kw) -> None:
    with atomic_path(dst, **kw) as tmp:
        shutil.copyfile(src, tmp)
