"""What the ``layerjam`` command guards against around every subcommand: the OS's faults.

- ``guarded`` runs a subcommand and turns what is not a bad input into one line on stderr and
  an exit code, never a traceback: Ctrl-C (``interrupted``, 130), an OS fault while writing a
  file (``ENOSPC``, ``EFBIG``, ``EIO``: the file and the reason, 1), a standard output that
  cannot be written (``/dev/full``: 1; a closed pipe: nothing, 141). The files are written
  atomically (``analytic.files``), so what was stored before the fault is whole and no
  temporary is left.
- ``standard_streams`` gives a process started with a closed stdin, stdout or stderr
  (``layerjam ... >&-``) /dev/null in their place, before any file is opened: else the first
  file opened would get descriptor 1 and the libraries' C output (PETSc, gmsh) would go into
  it.
- ``usable_home`` points the FEniCSx JIT cache (``$XDG_CACHE_HOME/fenics``), the
  configuration files DOLFINx and FFCx look up (``$XDG_CONFIG_HOME``) and matplotlib's folder
  at a private folder under the temporary directory when HOME cannot hold them
  (``HOME=/dev/null``, a read-only HOME).
- ``working_folder`` refuses a working folder that was deleted under the shell.
- matplotlib gets a temporary folder of its own, removed at exit, unless ``MPLCONFIGDIR`` is
  set (``layerjam.matplotlib_folder``): a run writes nothing outside its output folder but the
  FEniCSx JIT cache.
"""

from __future__ import annotations

import contextlib
import errno
import io
import os
import signal
import stat
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from layerjam.matplotlib_folder import remove_private_folders, use_private_folder

EXIT_FAULT = 1  # an OS fault during the work (full disk, file-size limit, stdout unwritable)
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as the shell reports a process Ctrl-C ended
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE: the reader of stdout has gone


def guarded(command: str, work: Callable[[], int]) -> int:
    """``work()``'s exit code, with the OS's faults as one line on stderr (see the module).

    Parameters
    ----------
    command
        The subcommand's name, for the messages ("" for none).
    work
        Runs the subcommand and returns its exit code.

    Returns
    -------
    int
        ``work()``'s code, or ``EXIT_BAD_INPUT`` (no usable working folder or HOME),
        ``EXIT_INTERRUPTED``, ``EXIT_FAULT`` or ``EXIT_BROKEN_PIPE``.
    """
    prog = f"layerjam {command}" if command else "layerjam"
    original = sys.stdout
    try:
        standard_streams()
        tag_stdout_faults()
        ignore_file_size_signal()
        problem = working_folder()
        use_private_folder()  # before matplotlib is imported; not ~/.config, ~/.cache
        problem = problem or usable_home()
        if problem:
            _say(f"{prog}: error: {problem}")
            return EXIT_BAD_INPUT
        code = work()
        if sys.stdout is not None:
            sys.stdout.flush()  # here, not at exit, where a fault would be reported
        return code
    except BrokenPipeError:  # `layerjam ... | head -1`: the reader has gone, so say nothing
        drop_stdout()
        return EXIT_BROKEN_PIPE
    except KeyboardInterrupt:
        _say(f"{prog}: interrupted")
        return EXIT_INTERRUPTED
    except OSError as err:
        if err.filename == STDOUT or stdout_broken():
            drop_stdout()
            _say(f"{prog}: error: cannot write {STDOUT}: {_reason(err)}")
        else:
            _say(f"{prog}: error: {describe(err)}")
        if getattr(err, "end_without_finalize", False):  # a library's clean-up would crash
            with contextlib.suppress(OSError, ValueError, AttributeError):
                sys.stdout.flush()
            remove_private_folders()  # atexit does not run
            os._exit(EXIT_FAULT)
        return EXIT_FAULT
    finally:
        if sys.stdout is not original and original is not None:
            with contextlib.suppress(OSError, ValueError):
                sys.stdout.flush()
            sys.stdout = original


STDOUT = "the standard output"


class _StdoutFile(io.FileIO):
    """Descriptor 1, whose write faults (``/dev/full``: ENOSPC) name the standard output."""

    def write(self, data: Any, /) -> int:
        try:
            return super().write(data)
        except BrokenPipeError:
            raise
        except OSError as err:
            raise OSError(err.errno, err.strerror, STDOUT) from None


def tag_stdout_faults() -> None:
    """Write the process's own stdout through ``_StdoutFile`` (not a test's capture)."""
    stream = sys.stdout
    if stream is None or stream is not sys.__stdout__ or not isinstance(stream, io.TextIOWrapper):
        return
    try:
        fd = stream.fileno()
        stream.flush()
    except (OSError, ValueError):
        return
    sys.stdout = io.TextIOWrapper(
        io.BufferedWriter(_StdoutFile(fd, "w", closefd=False)),
        encoding=stream.encoding,
        errors=stream.errors,
        line_buffering=stream.line_buffering,
    )


def describe(err: OSError) -> str:
    """An OS fault in words: the file and the reason (``cannot write out/curve.csv: No space
    left on device``).

    Parameters
    ----------
    err
        The fault.

    Returns
    -------
    str
        The words (the reason alone when the fault names no file).
    """
    if err.filename is None:
        return _reason(err)
    verb = "write" if err.errno in WRITE_ERRNOS else "use"
    return f"cannot {verb} {err.filename}: {_reason(err)}"


WRITE_ERRNOS = {errno.ENOSPC, errno.EFBIG, errno.EDQUOT, errno.EROFS, errno.EIO}


def _reason(err: OSError) -> str:
    return err.strerror or str(err) or type(err).__name__


def _say(line: str) -> None:
    with contextlib.suppress(OSError, ValueError, AttributeError):
        print(line, file=sys.stderr, flush=True)


def stdout_broken() -> bool:
    """True if what is buffered for stdout cannot be written (the fault was stdout's).

    Returns
    -------
    bool
        Whether flushing stdout fails.
    """
    if sys.stdout is None:
        return False
    try:
        sys.stdout.flush()
    except (OSError, ValueError):
        return True
    return False


def drop_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's final flush of what is still
    buffered does not fail again (and print "Exception ignored ...")."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):  # not a file (a test's capture), or none
        pass


def standard_streams() -> None:
    """/dev/null on each of descriptors 0, 1, 2 that is closed, and a Python stream on it."""
    for fd in (0, 1, 2):
        try:
            os.fstat(fd)
        except OSError:
            opened = os.open(os.devnull, os.O_RDWR)  # the lowest free descriptor: ``fd``
            if opened != fd:
                os.dup2(opened, fd)
                os.close(opened)
    if sys.stdout is None:
        sys.stdout = open(1, "w", closefd=False)  # noqa: SIM115 - the process's stream
    if sys.stderr is None:
        sys.stderr = open(2, "w", closefd=False)  # noqa: SIM115


def ignore_file_size_signal() -> None:
    """A file-size limit (``ulimit -f``) ends a process with SIGXFSZ, a core and no word of
    what; ignored, the write fails with EFBIG instead, which ``guarded`` reports."""
    if hasattr(signal, "SIGXFSZ"):
        with contextlib.suppress(ValueError, OSError):  # not the main thread
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)


def working_folder() -> str | None:
    """Why the working folder cannot be used (it was deleted), or None.

    Returns
    -------
    str | None
        The reason, with what to do.
    """
    try:
        os.getcwd()
    except OSError as err:
        return f"the working folder cannot be used ({_reason(err)}): change to an existing one"
    return None


def usable_home() -> str | None:
    """Point the JIT cache, the configuration look-ups and matplotlib's folder away from a HOME
    that cannot hold them (and HOME itself when it is no folder); the reason if no folder can
    be found at all, else None.

    Returns
    -------
    str | None
        The reason, or None (the environment set where needed).
    """
    home = Path(os.environ.get("HOME") or "/nonexistent")
    cache = Path(os.environ.get("XDG_CACHE_HOME") or home / ".cache")
    config = Path(os.environ.get("XDG_CONFIG_HOME") or home / ".config")
    mpl = Path(os.environ.get("MPLCONFIGDIR") or config / "matplotlib")
    wanted = {
        "XDG_CACHE_HOME": not _writable(cache),
        # DOLFINx and FFCx read $XDG_CONFIG_HOME/<name>/*.json, allowing only FileNotFoundError
        "XDG_CONFIG_HOME": not _lookup_safe(config),
        "MPLCONFIGDIR": not _writable(mpl),
        # PMIx and Open MPI read $HOME/.pmix/ and $HOME/.openmpi/ when MPI starts, and say so
        # on stderr when HOME is no folder
        "HOME": not home.is_dir(),
    }
    if not any(wanted.values()):
        return None
    try:
        private = private_folder()
    except OSError as err:
        return f"HOME ({home}) cannot hold the JIT cache and no temporary folder can: {err}"
    if wanted["XDG_CACHE_HOME"]:
        os.environ["XDG_CACHE_HOME"] = str(private / "cache")
    if wanted["XDG_CONFIG_HOME"]:
        os.environ["XDG_CONFIG_HOME"] = str(private / "config")  # absent: nothing to read
    if wanted["HOME"]:
        (private / "home").mkdir(exist_ok=True)
        os.environ["HOME"] = str(private / "home")
    if wanted["MPLCONFIGDIR"]:
        (private / "matplotlib").mkdir(exist_ok=True)
        os.environ["MPLCONFIGDIR"] = str(private / "matplotlib")
    return None


def private_folder() -> Path:
    """``<tmp>/layerjam-<uid>``, made 0700 and owned by this user (a fresh one otherwise).

    Returns
    -------
    Path
        The folder (it exists).
    """
    folder = Path(tempfile.gettempdir()) / f"layerjam-{os.getuid()}"
    with contextlib.suppress(FileExistsError):
        folder.mkdir(mode=0o700)
    info = os.lstat(folder)
    if stat.S_ISDIR(info.st_mode) and info.st_uid == os.getuid() and not info.st_mode & 0o077:
        return folder
    return Path(tempfile.mkdtemp(prefix="layerjam-"))


def _first_existing(path: Path) -> Path:
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def _writable(folder: Path) -> bool:
    """``folder`` is, or can be made, a folder this process can write in."""
    try:
        probe = _first_existing(folder)
        return probe.is_dir() and os.access(probe, os.W_OK | os.X_OK)
    except OSError:
        return False


def _lookup_safe(folder: Path) -> bool:
    """Opening a file under ``folder`` fails, if it does, with FileNotFoundError only."""
    try:
        return _first_existing(folder).is_dir()
    except OSError:
        return False
