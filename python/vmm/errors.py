"""The vmm.Error hierarchy: vmm's C error messages ("FILE:LINE[:COL]: field 'NAME': problem")
as Python exceptions carrying file, line, column and field."""
from __future__ import annotations

import re
from typing import Optional

_LOC = re.compile(r"(?P<file>[^\s:][^:]*?):(?P<line>\d+)(?::(?P<col>\d+))?: "
                  r"(?:(?:field|column) '(?P<field>[^']*)': )?")
_FILE = re.compile(r"(?P<file>[^\s:][^:]*?): ")


class Error(Exception):
    """A vmm error. message is vmm's text; file, line, column, field where it names them."""

    def __init__(self, message: str, file: Optional[str] = None, line: Optional[int] = None,
                 column: Optional[int] = None, field: Optional[str] = None):
        super().__init__(message)
        self.message = message
        self.file, self.line, self.column, self.field = file, line, column, field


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
    if any(w in msg for w in ("cannot open", "cannot read", "No such file", "cannot write", "cannot create")):
        f = _FILE.match(msg)
        return FileError(msg, f.group("file") if f else path)
    return ComputeError(msg, path)


def _rebuild(cls, message, file, line, column, field):
    return cls(message, file, line, column, field)


def _reduce(self):
    return (_rebuild, (type(self), self.message, self.file, self.line, self.column, self.field))


Error.__reduce__ = _reduce
