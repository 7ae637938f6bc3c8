# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Atomic file output: an interrupted run never leaves a half-written file behind."""

from contextlib import contextmanager
import os
from pathlib import Path
import tempfile
from typing import Iterator, Union

__all__ = ['atomic_path', 'atomic_write_text']

PathLike = Union[str, os.PathLike]


@contextmanager
def atomic_path(path: PathLike, suffix: str = '') -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` only on success.

    The temporary file (or folder, if the body creates one there instead) lives in the same
    directory, so the final ``os.replace`` is atomic on POSIX. On any exception it is removed
    and ``path`` is left untouched.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f'.{target.name}.', suffix=suffix + '.tmp',
                                    dir=str(target.parent))
    os.close(fd)
    tmp = Path(tmp_name)
    tmp.unlink()  # the body creates it (file or directory), as the writer needs
    try:
        yield tmp
        if tmp.is_dir() and target.is_dir():
            _remove_tree(target)
        os.replace(tmp, target)
    except BaseException:
        if tmp.is_dir():
            _remove_tree(tmp)
        elif tmp.exists():
            tmp.unlink()
        raise


def atomic_write_text(path: PathLike, text: str) -> None:
    """Write ``text`` to ``path`` atomically (UTF-8, fsynced before the rename)."""
    with atomic_path(path) as tmp:
        with open(tmp, 'w', encoding='utf-8') as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())


def _remove_tree(p: Path) -> None:
    for child in p.iterdir():
        if child.is_dir() and not child.is_symlink():
            _remove_tree(child)
        else:
            child.unlink()
    p.rmdir()
