"""matplotlib's configuration and cache folder for one run: private, temporary, removed at exit.

Without ``MPLCONFIGDIR`` matplotlib makes ``$XDG_CONFIG_HOME/matplotlib`` (``~/.config/
matplotlib``, left empty) and writes its font list into ``$XDG_CACHE_HOME/matplotlib`` on its
first import: files outside the output folder that the run did not ask for. A command that may
plot calls ``use_private_folder`` before matplotlib is imported; a folder the user gave
(``MPLCONFIGDIR``) is kept. The cost is the font list made again, 0.2-0.5 s a run.
"""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile

VARIABLE = "MPLCONFIGDIR"
_made: list[str] = []  # the folders this process made, removed at exit


def use_private_folder() -> str | None:
    """Point ``MPLCONFIGDIR`` at a fresh temporary folder unless it is set; remove the folder
    when the process ends (``atexit``, ``remove_private_folders``).

    Returns
    -------
    str | None
        The folder made, or None (the user's ``MPLCONFIGDIR`` kept, an earlier call's in use,
        or no temporary folder could be made: matplotlib's own choice then).
    """
    if os.environ.get(VARIABLE):
        return None
    try:
        folder = tempfile.mkdtemp(prefix="layerjam-matplotlib-")
    except OSError:
        return None
    if not _made:
        atexit.register(remove_private_folders)
    _made.append(folder)
    os.environ[VARIABLE] = folder
    return folder


def remove_private_folders() -> None:
    """Remove the folders ``use_private_folder`` made (and unset ``MPLCONFIGDIR`` if it is
    still one of them)."""
    while _made:
        folder = _made.pop()
        shutil.rmtree(folder, ignore_errors=True)
        if os.environ.get(VARIABLE) == folder:
            del os.environ[VARIABLE]
