"""The subcommands of the ``pendular`` command line, and what they share."""

from __future__ import annotations

import os


def check_output_file(path: str, option: str) -> None:
    """Refuse, before any work, an output file the command could not write: an empty
    name, a folder, a file in a folder that does not exist or is not writable. Raises
    ValueError naming ``option`` and the path (never a temporary name)."""
    if not str(path).strip():
        raise ValueError(f"{option}: the file name is empty")
    if os.path.isdir(path):
        raise ValueError(f"{option}: {path!r} is a folder; give a file name")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ValueError(f"{option}: cannot write {path!r}: folder {folder!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ValueError(f"{option}: cannot write {path!r}: folder {folder!r} is not writable")
