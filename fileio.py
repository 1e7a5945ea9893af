"""Atomic file writing: a file appears whole under its name, or not at all."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from .errors import InputError


def check_new_file(path: str | os.PathLike, force: bool) -> None:
    """Refuse to overwrite a user's file unless ``force``, to replace anything but a regular file,
    or to write into a missing folder."""
    target = Path(path)
    if target.exists() and not target.is_file():
        raise InputError(f"{target} exists and is not a regular file (a folder, device or pipe); "
                         "choose a file name")
    if target.exists() and not force:
        raise InputError(f"{target} exists; choose another name or add --force to overwrite it")
    existing = next(folder for folder in target.parents if folder.exists())
    if not existing.is_dir():
        raise InputError(f"{existing} is a file, not a folder; write {target.name} into a folder")
    if not target.parent.is_dir():
        raise InputError(f"folder {target.parent} does not exist; create it first")


TEMP_NAME_KEEP = 200
"""Characters of a file's name its temporary keeps (a name may have 255)."""


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it replaces ``path`` atomically.

    The temporary file lives in the same folder (so ``os.replace`` is atomic), is fsynced
    before the rename, and is removed if the block raises. A folder that refuses it is an
    InputError naming ``path``.
    """
    target = Path(path)
    try:       # the name cut so that a name the file system takes leaves room for the temporary's
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name[:TEMP_NAME_KEEP]}.", suffix=".tmp",
                                        dir=target.parent)
    except OSError as exc:
        raise InputError(f"cannot write {target} ({exc.strerror or exc}); check the folder and its "
                         "permissions") from None
    os.close(fd)
    tmp = Path(tmp_name)
    tmp.chmod(0o666 & ~_current_umask())  # mkstemp makes 0600; give the user's usual mode
    try:
        yield tmp
        with open(tmp, "rb+") as handle:
            os.fsync(handle.fileno())
        os.replace(tmp, target)
    finally:
        if tmp.exists():
            tmp.unlink()


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
