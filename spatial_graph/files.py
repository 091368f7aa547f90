"""Writing output files atomically (bytes, text, JSON, CSV tables and figures) and reading
input files within a size limit.

Every writer goes through :func:`write_atomic`: the data goes to a temporary file in the
target's folder, is flushed to disk, and is then renamed onto the target. A reader never
sees a half-written file, and a write that fails (a full disk, an interrupt, an error
while the data is produced) leaves the target as it was and no temporary file behind.

Every reader of an untrusted file (a robot model or profile, a PNML net, a property file)
goes through :func:`read_bounded`: it refuses anything that is not a regular file (a
device such as ``/dev/zero``, a FIFO, a socket, a directory; a symbolic link is judged by
its target) before reading a byte, and enforces its limit while reading (it reads at most
``limit + 1`` bytes, whatever the file system reports), so no input can exhaust memory.

This module sits in the bottom layer so that every layer writes through it; it imports
neither matplotlib nor any other plotting package (:func:`write_figure` takes a figure
made elsewhere).

Examples
--------
>>> import tempfile
>>> out = Path(tempfile.mkdtemp())
>>> path = write_csv(out / "t.csv", ["t", "x"], np.array([[0.0, 1.5], [0.001, 2.0]]))
>>> path.read_text().splitlines()
['t,x', '0,1.5', '0.001,2']
>>> write_json(out / "r.json", {"rmse": float("nan")})  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
spatial_graph.files.OutputError: ...r.json: rmse is nan: JSON has no NaN or infinity; ...
>>> sorted(p.name for p in out.iterdir())  # no temporary files left behind
['t.csv']
>>> read_bounded(out / "t.csv", 64, "table").splitlines()
[b't,x', b'0,1.5', b'0.001,2']
>>> read_bounded("/dev/zero", 64, "robot model")
Traceback (most recent call last):
...
spatial_graph.files.InputRefused: robot model /dev/zero: not a regular file (a character device)
>>> read_bounded(out / "t.csv", 8, "table")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
spatial_graph.files.InputRefused: table .../t.csv: larger than 8 bytes
"""

from __future__ import annotations

import io
import json
import math
import os
import stat
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from spatial_graph.errors import BimanualError, ErrorCode

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "InputRefused",
    "OutputError",
    "format_size",
    "read_bounded",
    "read_bounded_text",
    "json_text",
    "output_folder",
    "write_atomic",
    "write_bytes",
    "write_csv",
    "write_figure",
    "write_json",
    "write_text",
]


class OutputError(BimanualError, ValueError):
    """An output that cannot be written as asked (code ``output``), such as NaN in JSON;
    the message names the file and, for JSON, the key."""

    def __init__(self, message: str) -> None:
        BimanualError.__init__(self, ErrorCode.OUTPUT, message)


class InputRefused(BimanualError, OSError):
    """An input file refused before or while it is read (code ``schema``, as an unreadable
    task file): it is not a regular file, it is larger than its limit, it cannot be opened,
    or it is not UTF-8 text. The message names the file and the limit; ``reason`` is
    ``"not-regular"``, ``"too-large"``, ``"unreadable"`` or ``"not-text"``. Also an
    ``OSError``, so a caller that handles unreadable files handles these too."""

    def __init__(self, message: str, reason: str, limit: int | None = None) -> None:
        BimanualError.__init__(self, ErrorCode.SCHEMA, message)
        self.reason = reason
        self.limit = limit

    def __str__(self) -> str:
        return self.message


def format_size(n: int) -> str:
    """``n`` bytes as people write a limit: ``32 MiB``, ``4 KiB``, ``100 bytes``.

    >>> format_size(32 * 1024 * 1024), format_size(1536), format_size(100)
    ('32 MiB', '1536 bytes', '100 bytes')
    """
    for unit, size in (("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= size and n % size == 0:
            return f"{n // size} {unit}"
    return f"{n} bytes"


_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISFIFO, "a FIFO"),
    (stat.S_ISSOCK, "a socket"),
)


def _kind(mode: int) -> str:
    return next((name for test, name in _KINDS if test(mode)), "not a plain file")


def read_bounded(path: str | os.PathLike[str], limit_bytes: int, what: str = "") -> bytes:
    """The bytes of the regular file at ``path``, refused when it holds more than
    ``limit_bytes``.

    ``what`` names the kind of file in the messages (``"robot model"``, ``"PNML net"``).
    The target of ``path`` (after symbolic links) is checked before it is opened, and the
    open file again (so a file swapped in between is caught): a device, FIFO, socket or
    directory raises :class:`InputRefused` without reading, and so does a file that holds
    more than ``limit_bytes`` bytes, found while reading (at most ``limit_bytes + 1``
    bytes are read, whatever the file's reported size: ``/proc`` files report 0 and grow).
    """
    p = Path(path)
    name = f"{what} {p}" if what else str(p)
    try:
        mode = os.stat(p).st_mode
    except OSError as exc:
        raise InputRefused(
            f"{name}: cannot read it ({exc.strerror or type(exc).__name__})", "unreadable"
        ) from None
    if not stat.S_ISREG(mode):
        raise InputRefused(f"{name}: not a regular file ({_kind(mode)})", "not-regular")
    try:
        # O_NONBLOCK: a FIFO swapped in after the stat opens at once instead of blocking
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise InputRefused(
            f"{name}: cannot read it ({exc.strerror or type(exc).__name__})", "unreadable"
        ) from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise InputRefused(
                f"{name}: not a regular file ({_kind(os.fstat(fd).st_mode)})", "not-regular"
            )
        chunks: list[bytes] = []
        left = limit_bytes + 1
        while left > 0:
            chunk = os.read(fd, min(left, 1 << 20))
            if not chunk:
                break
            chunks.append(chunk)
            left -= len(chunk)
    except OSError as exc:
        if isinstance(exc, InputRefused):
            raise
        raise InputRefused(
            f"{name}: cannot read it ({exc.strerror or type(exc).__name__})", "unreadable"
        ) from None
    finally:
        os.close(fd)
    if left <= 0:
        raise InputRefused(
            f"{name}: larger than {format_size(limit_bytes)}", "too-large", limit_bytes
        )
    return b"".join(chunks)


def read_bounded_text(path: str | os.PathLike[str], limit_bytes: int, what: str = "") -> str:
    """:func:`read_bounded` decoded as UTF-8 (a byte-order mark is dropped); text that is
    not UTF-8 raises :class:`InputRefused` naming the byte."""
    data = read_bounded(path, limit_bytes, what)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        name = f"{what} {path}" if what else str(path)
        raise InputRefused(f"{name}: not UTF-8 text (byte {exc.start})", "not-text") from None


def output_folder(path: str | os.PathLike[str]) -> Path:
    """``path`` as a folder to write into, created with its parents if needed; a clear
    :class:`NotADirectoryError` (an ``OSError``, as the file system's own) when it is a
    file."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(f"output path {out} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    return out


def write_atomic(path: str | os.PathLike[str], data: str | bytes) -> None:
    """Write ``data`` (text as UTF-8) to ``path`` through a temporary file in the same
    folder and a rename, so no reader ever sees a half-written file.

    An ``OSError`` names ``path``, never the temporary file; the temporary file is removed
    whatever goes wrong."""
    target = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(
            dir=target.parent or ".", prefix=f".{target.name}.", suffix=".tmp"
        )
    except OSError as exc:  # name the file asked for, not the temporary one
        raise type(exc)(exc.errno, f"cannot write {target}: {exc.strerror}") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data.encode() if isinstance(data, str) else data)
            fh.flush()
            os.fsync(fh.fileno())
        # mkstemp makes the file private (0600); give it the permissions a plain open would
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except BaseException as exc:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise type(exc)(exc.errno, f"cannot write {target}: {exc.strerror}") from None
        raise


def write_text(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically; returns ``path``."""
    write_atomic(path, text)
    return path


def write_bytes(path: Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; returns ``path``."""
    write_atomic(path, data)
    return path


def _non_finite(data: object, where: str = "") -> tuple[str, float] | None:
    """Where in ``data`` the first NaN or infinity sits (``a.b[2]``, ``(top level)``) and
    the number, or ``None`` when every number is finite."""
    if isinstance(data, float):
        return None if math.isfinite(data) else (where or "(top level)", data)
    if isinstance(data, dict):
        for key, value in data.items():
            found = _non_finite(value, f"{where}.{key}" if where else str(key))
            if found is not None:
                return found
    elif isinstance(data, list | tuple):
        for i, value in enumerate(data):
            found = _non_finite(value, f"{where}[{i}]")
            if found is not None:
                return found
    return None


def json_text(data: object, where: str = "output", indent: int | None = 2) -> str:
    """``data`` as JSON text. JSON has no NaN or infinity: a non-finite float raises
    :class:`OutputError` naming ``where`` and the key, so no output ever holds one."""
    try:
        return json.dumps(data, indent=indent, allow_nan=False)
    except ValueError as exc:
        found = _non_finite(data)
        if found is None:
            raise
        key, value = found
        raise OutputError(
            f"{where}: {key} is {value!r}: JSON has no NaN or infinity; "
            "write null or a string instead"
        ) from exc


def write_json(path: Path, data: object) -> Path:
    """Write ``data`` as indented JSON atomically; returns ``path``.

    JSON has no NaN or infinity: a non-finite float raises :class:`OutputError` naming its
    key, and nothing is written."""
    return write_text(path, json_text(data, str(path)) + "\n")


def write_csv(path: Path, header: Sequence[str], rows: np.ndarray, fmt: str = "%.6g") -> Path:
    """Write a numeric table with a header line atomically; returns ``path``."""
    buf = io.StringIO()
    np.savetxt(buf, rows, delimiter=",", header=",".join(header), comments="", fmt=fmt)
    return write_text(path, buf.getvalue())


def write_figure(path: Path, fig: Figure, dpi: int = 110) -> Path:
    """Render ``fig`` to PNG in memory (``dpi``, tight bounding box), then write it
    atomically; returns ``path``."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    write_atomic(path, buf.getvalue())
    return path
