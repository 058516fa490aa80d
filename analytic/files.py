"""Files that survive a killed run, output paths checked before any work (stdlib only).

Every file goes to a temporary name in its own folder, is flushed to disk (fsync) and renamed
over the final name (``os.replace``), so a reader or a killed run never sees half a file. Files
get mode 0666 less the process umask (0644 under the usual umask 022), like ``open()`` would
give them; ``tempfile.mkstemp`` alone would leave them 0600. ``check_output_dir`` and
``check_output_file`` let a command refuse a bad ``--out`` or ``--png`` before any work, with
one line naming the option.

The one writer of every package (``meshes``, ``fem``, ``verify``): it sits here, at the bottom
of the data flow analytic -> meshes -> fem -> verify, so that none of them imports upwards.
"""

from __future__ import annotations

import contextlib
import csv
import errno
import hashlib
import io
import os
import shutil
import stat
import tempfile
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

CHUNK = 1 << 20  # [bytes] a file is hashed this much at a time


def sha256_of(path: str | os.PathLike[str]) -> str:
    """The sha256 of a file's bytes, ``sha256:<hex>``: the form every manifest and record of
    layerjam stores (read in blocks of ``CHUNK``)."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(CHUNK):
            h.update(block)
    return "sha256:" + h.hexdigest()


def file_mode() -> int:
    """0666 less the umask: the mode ``open(path, "w")`` would give a new file."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:  # not supported (e.g. some network file systems)
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """A temporary path beside ``path`` to write to; renamed over ``path`` when the block ends.

    The temporary name keeps the suffix (writers such as matplotlib pick the format by it). On
    an exception the temporary file is removed and ``path`` is left as it was.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        # a unique name (two runs may write one folder), short enough beside any legal name
        fd, name = tempfile.mkstemp(
            dir=path.parent, prefix=f".{path.stem[:TEMP_STEM]}.", suffix=f".tmp{path.suffix[:16]}"
        )
    except OSError as err:
        raise _naming(err, path) from err
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.chmod(tmp, file_mode())
        os.replace(tmp, path)
    except OSError as err:  # ENOSPC, EFBIG, EIO: the final name is the one to report
        tmp.unlink(missing_ok=True)
        raise _naming(err, path) from err
    except BaseException:  # KeyboardInterrupt too: no temporary is left behind
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(path.parent)


def _naming(err: OSError, path: Path) -> OSError:
    """``err`` as an ``OSError`` of the same errno (and subclass) naming ``path``, the file
    the user asked for, not the temporary that was being written."""
    if err.errno is None:
        return err
    return OSError(err.errno, err.strerror, str(path))


TEMP_STEM = 64  # characters of the final name kept in a temporary's name


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (fsync, rename; mode 0666 less the umask)."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def csv_text(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """A CSV table as text, one header line and ``\n`` line ends (pandas reads it): the one
    CSV format of every package's files.

    Numbers are plain decimal text: a float subclass (numpy's float64) is written as the float
    it is (``repr(float(v))``), since the csv module writes floats through their ``repr``,
    which under numpy 2 is ``np.float64(0.5)``.
    """
    buf = io.StringIO()
    out = csv.writer(buf, lineterminator="\n")
    out.writerow(header)
    out.writerows([_plain_cell(v) for v in row] for row in rows)
    return buf.getvalue()


def _plain_cell(v: Any) -> Any:
    if isinstance(v, float) and type(v) is not float:
        return repr(float(v))
    return v


@contextlib.contextmanager
def atomic_files(folder: str | os.PathLike[str]) -> Iterator[Path]:
    """A fresh temporary folder inside ``folder`` for writers that make several files that
    refer to each other by name (XDMF + HDF5); each file is moved into ``folder`` atomically
    when the block ends, the temporary folder removed in any case."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(dir=folder, prefix=".tmp-"))
    except OSError as err:
        raise _naming(err, folder) from err
    try:
        yield tmp
        for src in sorted(tmp.iterdir()):
            with open(src, "rb+") as f:
                os.fsync(f.fileno())
            os.chmod(src, file_mode())
            os.replace(src, folder / src.name)
        _fsync_dir(folder)
    except OSError as err:
        raise _naming(err, folder / Path(err.filename or "").name) from err
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def remove_outputs(folder: str | os.PathLike[str], patterns: Iterable[str]) -> list[Path]:
    """Delete the files of ``folder`` matching the glob ``patterns`` (an earlier run's outputs)
    and left-over temporary files of a killed write; empty sub-folders that held them too.

    Returns the removed files. Files that match no pattern (the user's own) are kept.
    """
    folder = Path(folder)
    removed: list[Path] = []
    if not folder.is_dir():
        return removed
    for pattern in (*patterns, ".*.tmp*"):
        for p in sorted(folder.glob(pattern)):
            if p.is_file() or p.is_symlink():
                p.unlink()
                removed.append(p)
    for p in sorted(folder.glob(".tmp-*")):
        if p.is_dir():
            shutil.rmtree(p, ignore_errors=True)
    for pattern in patterns:
        parent = (folder / pattern).parent
        if parent != folder and parent.is_dir() and not any(parent.iterdir()):
            parent.rmdir()
    return removed


def check_room(path: str | os.PathLike[str], nbytes: int, named: Path | None = None) -> None:
    """``OSError`` (EFBIG or ENOSPC, naming ``named`` or ``path``) unless a file of
    ``nbytes`` fits under the file-size limit (``ulimit -f``) and in its folder's free space:
    for the writers that do not report a failed write (gmsh) or crash after one (HDF5)."""
    path = Path(path)
    where = str(named or path)
    limit = _file_size_limit()
    if limit is not None and nbytes > limit:
        raise OSError(
            errno.EFBIG,
            f"File too large: about {_size(nbytes)}, over the file-size limit of {_size(limit)}",
            where,
        )
    try:
        info = os.statvfs(_first_folder(path.parent))
    except OSError:  # not supported: the write will tell
        return
    free = info.f_bavail * info.f_frsize
    if nbytes > free:
        why = f"No space left on device: {_size(nbytes)} needed, {_size(free)} free"
        raise OSError(errno.ENOSPC, why, where)


def _file_size_limit() -> int | None:
    try:
        import resource
    except ImportError:  # not POSIX
        return None
    soft = resource.getrlimit(resource.RLIMIT_FSIZE)[0]
    return None if soft == resource.RLIM_INFINITY else int(soft)


def _first_folder(folder: Path) -> Path:
    while not folder.is_dir() and folder != folder.parent:
        folder = folder.parent
    return folder


def check_complete_msh(path: str | os.PathLike[str], named: Path | None = None) -> None:
    """``OSError`` (EIO, naming ``named`` or ``path``) unless the .msh file ends with a
    ``$End...`` line: gmsh does not report a failed write (a full disk, a file-size limit),
    it leaves the file cut short."""
    path = Path(path)
    with open(path, "rb") as f:
        f.seek(max(0, path.stat().st_size - 256))
        tail = f.read()
    last = tail.rstrip().rsplit(b"\n", 1)[-1]
    if not last.startswith(b"$End"):
        raise OSError(
            errno.EIO,
            "Input/output error: gmsh wrote it cut short (a full disk or a file-size limit)",
            str(named or path),
        )


class OutputPathError(ValueError):
    """An output path that cannot be written; the message names the option."""


def path_argument(text: str) -> Path:
    """The ``type`` of a path option (argparse): the path, or ``ArgumentTypeError`` for an
    empty one, which ``Path`` would read as ``.``, the working folder, without a word (``--out
    ''`` wrote its files there)."""
    import argparse

    if not text.strip():
        raise argparse.ArgumentTypeError(
            "an empty path (name a folder or file; '.' for the working folder)"
        )
    return Path(text)


def check_output_dir(path: str | os.PathLike[str], option: str = "--out") -> Path:
    """Raise ``OutputPathError`` naming ``option`` unless ``path`` is (or can be made) a
    folder that a file can be written in: not a file, a broken link or a link loop, not under
    a file, no name too long; proven by making the missing folders and a probe file in the
    last, all removed again (nothing is left by the check)."""
    path = Path(path)
    with _unusable(option, path):
        return _check_output_dir(path, option)


def _check_output_dir(path: Path, option: str) -> Path:
    _check_link(path, option, path)
    try:  # one stat: the folder may come and go meanwhile (another rank's probe)
        is_folder = stat.S_ISDIR(os.stat(path).st_mode)
    except FileNotFoundError:
        is_folder = False
    else:
        if not is_folder:
            raise OutputPathError(f"{option}: {path} exists and is not a folder")
    _check_parents(path if is_folder else path.parent, option, path)
    _probe(path, option, path)
    return path


def check_output_file(path: str | os.PathLike[str], option: str, suffix: str | None = None) -> Path:
    """Raise ``OutputPathError`` naming ``option`` unless a file can be written at ``path``:
    its folder passes ``check_output_dir``, its name fits the file system and, with ``suffix``
    (``.png``), ends in it (a writer that picks the format by the suffix would otherwise write
    another file or format than the one named). A symbolic link there is refused: the file
    written is the one named, never a link's target."""
    path = Path(path)
    with _unusable(option, path):
        return _check_output_file(path, option, suffix)


def _check_output_file(path: Path, option: str, suffix: str | None = None) -> Path:
    _check_link(path, option, path)
    if path.is_symlink():
        raise OutputPathError(
            f"{option}: {path} is a symbolic link (name the file itself: {path.resolve()})"
        )
    if suffix is not None and path.suffix != suffix:
        raise OutputPathError(f"{option}: {path} must end in {suffix}, got {path.suffix or 'none'}")
    if path.is_dir():
        raise OutputPathError(f"{option}: {path} is a folder, not a file")
    if path.exists() and not os.access(path, os.W_OK):
        raise OutputPathError(f"{option}: {path} is not writable")
    if not path.name:
        raise OutputPathError(f"{option}: {path} names no file")
    _check_parents(path.parent, option, path)
    limit = _name_max(path.parent)
    if len(os.fsencode(path.name)) > limit:
        raise OutputPathError(
            f"{option}: the file name is longer than the file system's {limit} bytes: "
            f"{path.name[:40]}..."
        )
    _probe(path.parent, option, path)
    return path


@contextlib.contextmanager
def _unusable(option: str, path: Path) -> Iterator[None]:
    """An ``OSError`` of a check (a name too long even to look up) as one naming the option."""
    try:
        yield
    except OSError as err:
        raise OutputPathError(
            f"{option}: {path} cannot be written: {err.strerror or err}"
        ) from None


def _name_max(folder: Path) -> int:
    probe = folder
    while not probe.is_dir() and probe != probe.parent:
        probe = probe.parent
    try:
        return int(os.pathconf(probe, "PC_NAME_MAX"))
    except (OSError, ValueError):
        return 255


def _check_link(path: Path, option: str, named: Path) -> None:
    """A link that leads nowhere (dangling, or a loop) at ``path``."""
    if not path.is_symlink():
        return
    try:
        path.resolve(strict=True)
    except RuntimeError:  # Python < 3.13 raises it for a loop
        raise OutputPathError(f"{option}: {named}: {path} is a symbolic link loop") from None
    except OSError as err:
        why = "a symbolic link loop" if err.errno == errno.ELOOP else "a broken link"
        raise OutputPathError(f"{option}: {named}: {path} is {why}") from None


def _probe(folder: Path, option: str, named: Path) -> None:
    """Make the missing folders of ``folder`` and a probe file in it, then remove them all:
    what a write will meet (a read-only or pseudo file system such as /proc, a name too long,
    a full inode table) is met now, before any work. Other processes (the ranks of an MPI
    run) may probe the same folder at once: a folder one of them removed is made again."""
    for attempt in range(PROBE_ATTEMPTS):
        try:
            _make_and_remove(folder)
            return
        except FileNotFoundError as err:  # a folder another probe removed, or /proc's ENOENT
            if attempt + 1 < PROBE_ATTEMPTS:
                continue
            failure: OSError = err
        except OSError as err:
            failure = err
        where = failure.filename
        shown = f" ({where})" if where and Path(where) != named else ""
        why = failure.strerror or str(failure)
        raise OutputPathError(f"{option}: {named} cannot be written: {why}{shown}") from None


PROBE_ATTEMPTS = 10


def _make_and_remove(folder: Path) -> None:
    made: list[Path] = []
    try:
        missing = []
        probe = folder
        while not probe.exists():
            missing.append(probe)
            probe = probe.parent
        for p in reversed(missing):
            try:
                p.mkdir()
            except FileExistsError:  # another process made it meanwhile
                continue
            made.append(p)
        fd, name = tempfile.mkstemp(dir=folder, prefix=".probe-", suffix=".tmp")
        os.close(fd)
        os.unlink(name)
    finally:
        for p in reversed(made):
            with contextlib.suppress(OSError):  # not empty: someone else writes there now
                p.rmdir()


def _check_parents(folder: Path, option: str, path: Path) -> None:
    """The first existing folder of ``folder`` and its ancestors is a writable folder. Each
    look is one stat: another rank's probe may make and remove ``folder`` meanwhile."""
    probe = folder
    while True:
        try:
            mode = os.stat(probe).st_mode
        except OSError:  # absent (or under a file: its parent tells)
            if probe.is_symlink():  # a dangling link or a loop
                _check_link(probe, option, path)
            if probe == probe.parent:
                return
            probe = probe.parent
            continue
        if not stat.S_ISDIR(mode):
            raise OutputPathError(f"{option}: {path} is under {probe}, which is a file")
        if os.access(probe, os.W_OK | os.X_OK):
            return
        if os.path.lexists(probe):
            raise OutputPathError(f"{option}: {path}: {probe} is not writable")


class InputFileError(ValueError):
    """An input file that cannot be read as one (the message names it)."""


def read_input_bytes(path: str | os.PathLike[str], limit: int) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes; ``InputFileError`` naming it
    otherwise. A FIFO, a device (/dev/zero), a socket or a folder is refused without reading
    it (opened non-blocking, so that a FIFO without a writer does not hang); at most
    ``limit + 1`` bytes are read, so a file that grows while read is refused too."""
    path = Path(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise InputFileError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise InputFileError(f"{path}: is a folder, not a file") from None
    except OSError as err:
        raise InputFileError(f"{path}: cannot be read ({err.strerror})") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            kind = "a folder" if stat.S_ISDIR(mode) else "not a regular file (a FIFO or device)"
            raise InputFileError(f"{path}: is {kind}, not a file")
        chunks = []
        size = 0
        while size <= limit:
            chunk = os.read(fd, min(1 << 20, limit + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as err:
        raise InputFileError(f"{path}: cannot be read ({err.strerror})") from None
    finally:
        os.close(fd)
    if size > limit:
        raise InputFileError(f"{path}: larger than {_size(limit)}")
    return b"".join(chunks)


def read_input_text(path: str | os.PathLike[str], limit: int, encoding: str = "utf-8") -> str:
    """``read_input_bytes`` decoded; ``InputFileError`` naming the file if it is not text."""
    data = read_input_bytes(path, limit)
    try:
        return data.decode(encoding)
    except UnicodeDecodeError as err:
        raise InputFileError(f"{path}: not {encoding} text (byte {err.start})") from None


def _size(n: int) -> str:
    return f"{n / 1e6:.3g} MB" if n >= 10**6 else f"{n} bytes"
