"""Small I/O helpers: atomic file writes, JSON of numpy values and safe output file names."""

from __future__ import annotations

import json
import os
import re
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["atomic_write_bytes", "atomic_write_json", "atomic_write_text", "path_inside",
           "safe_filename", "to_jsonable"]

_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


def safe_filename(s: object, default: str = "unnamed") -> str:
    """A file-name component made of ``[A-Za-z0-9._-]`` only, from any user-derived string.

    Every other run of characters (path separators, spaces, ``..`` segments' slashes,
    non-ASCII) becomes one ``_``; leading dots are removed, so the result is never ``.``,
    ``..`` or a hidden file; an empty result is ``default``. Use it for config names, case
    names, task names and labels that end up in output file names.
    """
    out = _UNSAFE.sub("_", str(s)).lstrip(".")
    return out[:200] or default


def path_inside(root: str | Path, name: str | Path) -> Path:
    """``root / name``, refusing (``ValueError``) any path that resolves outside ``root``.

    ``name`` may contain sub-folders; absolute names, ``..`` escapes and symbolic links
    that lead out of ``root`` are refused, naming the path.
    """
    base = Path(root).resolve()
    target = (base / name).resolve()
    if target != base and not target.is_relative_to(base):
        raise ValueError(f"output file name {str(name)!r} resolves to {target}, outside the "
                         f"output folder {base}")
    return Path(root) / name


def to_jsonable(obj: Any) -> Any:
    """numpy scalars/arrays and tuples -> plain JSON types (NaN/inf are rejected)."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        return float(obj)
    return obj


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (temporary file in the same folder, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        # mkstemp creates 0600: give the file the mode an ordinary open() would
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write text (UTF-8) atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path: str | Path, obj: Any) -> Path:
    """Write JSON atomically (indent 2, strict: NaN is an error)."""
    return atomic_write_text(path, json.dumps(to_jsonable(obj), indent=2, allow_nan=False) + "\n")
