"""The vmm.Error hierarchy: vmm's C error messages ("FILE:LINE[:COL]: field 'NAME': problem")
as Python exceptions carrying file, line, column and field."""
from __future__ import annotations

import re
from typing import Any, Dict, Optional, Tuple, Type

_LOC = re.compile(r"(?P<file>[^\s:][^:]*?):(?P<line>\d+)(?::(?P<col>\d+))?: "
                  r"(?:(?:field|column) '(?P<field>[^']*)': )?")
_FILE = re.compile(r"(?P<file>[^\s:][^:]*?): ")


class Error(Exception):
    """A vmm error. message is vmm's text; file, line, column, field where it names them."""

    def __init__(self, message: str, file: Optional[str] = None, line: Optional[int] = None,
                 column: Optional[int] = None, field: Optional[str] = None) -> None:
        super().__init__(message)
        self.message = message
        self.file, self.line, self.column, self.field = file, line, column, field
        self.failed: Dict[str, str] = {}  # vmm.dask: the runs that failed, path -> message

    def __reduce__(self) -> Tuple[Any, ...]:
        return (_rebuild, (type(self), self.message, self.file, self.line, self.column, self.field, self.failed))


class FileError(Error):
    """A file that cannot be opened, read or written."""


class ParseError(Error):
    """A file whose content is wrong: file, line (and column, field) name where."""


class UsageError(Error, ValueError):
    """A bad argument from Python: wrong shape, dtype, option value."""


class ComputeError(Error):
    """A computation that failed (singular regression, diverging simulation, ...)."""


def from_message(msg: str, path: Optional[str] = None) -> Error:
    """The exception for one vmm_err message."""
    m = _LOC.search(msg)
    if m and (path is None or m.group("file").endswith(path) or path.endswith(m.group("file"))):
        return ParseError(msg, m.group("file"), int(m.group("line")),
                          int(m.group("col")) if m.group("col") else None, m.group("field"))
    if any(w in msg for w in ("cannot open", "cannot read", "No such file", "cannot write", "cannot create",
                              "read error", "write error", "cannot replace", "cannot sync")):
        f = _FILE.match(msg)
        return FileError(msg, f.group("file") if f else path)
    return ComputeError(msg, path)


_OPTION = re.compile(r"field '(?P<field>[^']*)': ")


def usage_from_message(msg: str) -> UsageError:
    """The UsageError of an options check's message ("field 'trim': nan: must be ..."), its
    field in .field."""
    m = _OPTION.match(msg)
    return UsageError(msg, field=m.group("field") if m else None)


def _rebuild(cls: Type[Error], message: str, file: Optional[str], line: Optional[int], column: Optional[int],
             field: Optional[str], failed: Optional[Dict[str, str]] = None) -> Error:
    e = cls(message, file, line, column, field)
    e.failed = dict(failed or {})
    return e
