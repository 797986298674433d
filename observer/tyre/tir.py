"""Reader and writer for TNO ``.tir`` tyre property files (MF-Tyre / MF-Swift, MFeval, Adams).

The format, as this module understands it::

    $------------------------------------------------------------ a comment line
    ! : TIRE_VERSION : MF 6.2            <- also a comment line ("!" or "$" first)
    [MODEL]                              <- a section header
    FITTYP                   = 62        $ trailing comment (also after "!")
    TYRESIDE                 = 'RIGHT'   <- quoted string
    PKY1                     = -2.2841E+01  <- scientific notation (a Fortran "D" exponent is accepted)
    {radial width}                       <- a table header; table rows (numbers only) are kept verbatim

Every key is kept, known to the tyre model or not, in file order with its section and trailing
comment, so ``write_tir(read_tir(p))`` reproduces every value. Key names are case-insensitive
(stored upper-case). A syntax error names the file and line.

``read_tir`` returns the raw :class:`TirFile`; ``observer.tyre.params.load_tir`` builds the validated
parameter object from it (a missing required key is reported there, with file and key).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator, Union

Value = Union[int, float, str]

_INT_RE = re.compile(r"^[+-]?\d+$")
_FLOAT_RE = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eEdD][+-]?\d+)?$")
_KEY_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


class TirSyntaxError(ValueError):
    """A line of a .tir file cannot be parsed. str() names file and line."""

    def __init__(self, file: str | Path, line_no: int, message: str, line: str = ""):
        self.file = str(file)
        self.line_no = line_no
        super().__init__(f"{self.file}:{line_no}: {message}" + (f": {line.strip()!r}" if line else ""))


@dataclass
class TirEntry:
    """One line of a section: a ``KEY = value`` pair, or a verbatim line (comment, table)."""

    key: str | None
    value: Value | None = None
    comment: str = ""          # trailing comment text including its "$" or "!" marker
    raw: str | None = None     # verbatim text for non key/value lines
    line_no: int = 0


@dataclass
class TirSection:
    name: str                   # upper-case, without brackets; "" for lines before the first section
    entries: list[TirEntry] = field(default_factory=list)


@dataclass
class TirFile:
    """The parsed file: sections in order, each with its entries in order."""

    sections: list[TirSection]
    path: str = "<memory>"

    def items(self) -> Iterator[tuple[str, str, Value]]:
        """(section, key, value) for every key/value line, in file order."""
        for sec in self.sections:
            for e in sec.entries:
                if e.key is not None:
                    yield sec.name, e.key, e.value

    def find(self, key: str) -> tuple[TirSection, TirEntry] | None:
        key = key.upper()
        for sec in self.sections:
            for e in sec.entries:
                if e.key == key:
                    return sec, e
        return None

    def get(self, key: str, default=None):
        hit = self.find(key)
        return default if hit is None else hit[1].value

    def set(self, key: str, value: Value, section: str = "COEFFICIENTS", comment: str = "") -> None:
        """Change a key's value where it is, or append it to ``section`` (created if absent)."""
        hit = self.find(key)
        if hit is not None:
            hit[1].value = value
            if comment:
                hit[1].comment = comment
            return
        sec = next((s for s in self.sections if s.name == section.upper()), None)
        if sec is None:
            sec = TirSection(section.upper())
            self.sections.append(sec)
        sec.entries.append(TirEntry(key.upper(), value, comment))


def _split_comment(text: str) -> tuple[str, str]:
    """Split ``text`` at the first "$" or "!" outside quotes: (content, comment-with-marker)."""
    quote = None
    for i, ch in enumerate(text):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch in "$!":
            return text[:i], text[i:]
    return text, ""


def parse_value(text: str, file: str | Path = "<memory>", line_no: int = 0, line: str = "") -> Value:
    """A .tir value: quoted string, integer, float (e/E/d/D exponent), or a bare word (kept as str)."""
    t = text.strip()
    if not t:
        raise TirSyntaxError(file, line_no, "missing value after '='", line)
    if t[0] in "'\"":
        if len(t) < 2 or t[-1] != t[0]:
            raise TirSyntaxError(file, line_no, "unterminated quoted string", line)
        return t[1:-1]
    if _INT_RE.match(t):
        return int(t)
    if _FLOAT_RE.match(t):
        return float(t.replace("d", "e").replace("D", "e"))
    if " " in t or "\t" in t:
        raise TirSyntaxError(file, line_no, "value is neither a number nor a quoted string", line)
    return t


def parse_tir(text: str, path: str | Path = "<memory>") -> TirFile:
    sections = [TirSection("")]
    for line_no, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped[0] in "$!" or stripped[0] == "{":
            sections[-1].entries.append(TirEntry(None, raw=line.rstrip(), line_no=line_no))
            continue
        if stripped.startswith("["):
            end = stripped.find("]")
            if end < 0:
                raise TirSyntaxError(path, line_no, "section header without ']'", line)
            sections.append(TirSection(stripped[1:end].strip().upper()))
            continue
        content, comment = _split_comment(line)
        if "=" not in content:
            # table rows (e.g. [SHAPE] radial/width pairs) are numbers only: keep them verbatim
            if all(_FLOAT_RE.match(tok) for tok in content.split()):
                sections[-1].entries.append(TirEntry(None, raw=line.rstrip(), line_no=line_no))
                continue
            raise TirSyntaxError(path, line_no, "expected 'KEY = value'", line)
        key, _, value = content.partition("=")
        key = key.strip()
        if not _KEY_RE.match(key):
            raise TirSyntaxError(path, line_no, f"bad key name {key!r}", line)
        sections[-1].entries.append(
            TirEntry(key.upper(), parse_value(value, path, line_no, line), comment.strip(), line_no=line_no))
    if not sections[0].entries:
        sections.pop(0)
    return TirFile(sections, str(path))


def read_tir(path: str | Path) -> TirFile:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise FileNotFoundError(f"{p}: cannot read tyre file ({exc.strerror})") from exc
    return parse_tir(text, p)


def format_value(value: Value) -> str:
    """A value in .tir syntax. A float must be finite: the format has no NaN or infinity (the reader
    would take 'nan' for a bare word), so writing one is an error, not a silent substitute."""
    if isinstance(value, bool):
        return str(int(value))
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"{value!r} is not finite (a .tir value must be a finite number)")
        return repr(value)   # repr round-trips a float exactly
    return f"'{value}'"


def format_tir(tir: TirFile) -> str:
    """The file's text; a value that cannot be written raises ValueError naming file, section, key."""
    out: list[str] = []
    for sec in tir.sections:
        if sec.name:
            out.append(f"[{sec.name}]")
        for e in sec.entries:
            if e.key is None:
                out.append(e.raw or "")
            else:
                try:
                    text = format_value(e.value)
                except ValueError as exc:
                    raise ValueError(f"{tir.path}: [{sec.name}] {e.key}: {exc}") from None
                line = f"{e.key:<25}= {text}"
                if e.comment:
                    line = f"{line:<45} {e.comment}"
                out.append(line)
    return "\n".join(out) + "\n"


def write_tir_file(tir: TirFile, path: str | Path) -> None:
    Path(path).write_text(format_tir(tir), encoding="utf-8")
