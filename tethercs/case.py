"""Case files: TOML text <-> :class:`~tethercs.model.TetheredSystem`.

A case file is data, never code. Its tables and keys are those of the model objects: the reader
walks the dataclass fields and their metadata (kinds "quantity", "choice", "integer", "section"),
so a field added to the model is a key of the case file without a change here. Quantities are
numbers in SI or strings with units (``"4000 ft"``), see :mod:`tethercs.units`.

Every error is a :class:`~tethercs.errors.CaseError` naming the full dotted path of the key
(``body.attachment.x``), the value and what is allowed.

Layout::

    name, description                      (display_units: optional, inferred from the units)
    [environment]  [cable]  [body]  [body.inertia]  [body.attachment]  [body.center_of_buoyancy]
    [body.aerodynamics.lift]  (.drag, .pitching_moment): coefficients = [...], alpha_ref, or
                              alpha = ["0 deg", ...], values = [...]
    [body.derivatives]  [analysis]
"""

from __future__ import annotations

import dataclasses
import functools
import os
import re
import stat
import tomllib
import typing
from importlib import resources
from pathlib import Path

import tomli_w

from .bodies import read_bodies
from .lower_end import free_body_kind, read_lower_end
from .errors import CaseError
from .model import (Curve, Environment, TetheredSystem, did_you_mean, relocate,
                    section_class)
from .units import describe_quantity, parse_quantity, quantity_text, unit_system

__all__ = ["load_case", "save_case", "list_cases", "case_from_dict", "case_to_dict"]

_CURVE_KEYS = ("coefficients", "alpha_ref", "alpha", "values")
_PACKAGED_NAME = re.compile(r"^[A-Za-z0-9_-]+$")
MAX_CASE_BYTES = 1 << 20  # 1 MiB: the packaged cases are some 6 KB
MAX_NESTING = 32  # levels of arrays and inline tables
MAX_KEY_PARTS = 16  # names of one dotted key
MAX_NUMBER_DIGITS = 100
_HEADER = "# tethercs case file: plain numbers are SI, strings carry their units.\n"


@dataclasses.dataclass(frozen=True)
class _Key:
    """One case-file key: a field of a model class."""

    name: str
    kind: str  # "quantity", "quantities", "choice", "integer", "section" or "text"
    meta: typing.Mapping
    required: bool
    default: typing.Any  # the value the model takes when the key is absent
    cls: type | None  # the model class of a section


@functools.cache
def _keys(cls):
    """Name -> _Key of the fields of ``cls`` that a case file may set, in declaration order."""
    hints = typing.get_type_hints(cls)
    keys = {}
    for f in dataclasses.fields(cls):
        section_cls = section_class(hints[f.name])
        kind = f.metadata.get("kind") or ("section" if section_cls else
                                          "text" if hints[f.name] is str else None)
        if kind in (None, "function") or not f.init:  # functions are Python-only
            continue
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        default = (None if required else f.default if f.default is not dataclasses.MISSING
                   else f.default_factory())
        keys[f.name] = _Key(f.name, kind, f.metadata, required, default, section_cls)
    return keys


def _join(path, name):
    return f"{path}.{name}" if path else name


# ----------------------------------------------------------------------------------------------
# Reading


class _Reader:
    """State of one reading: the raw text of each quantity and the unit systems it used."""

    def __init__(self, default_name=""):
        self.default_name = default_name
        self.raw = {}
        self.votes = {"US": 0, "SI": 0}

    def quantity(self, value, unit, path):
        if isinstance(value, str):
            self.raw[path] = value
            system = unit_system(value)
            if system:
                self.votes[system] += 1
        return parse_quantity(value, unit, path)

    def display_units(self):
        """US when most quantities with units were written in US customary units."""
        return "US" if self.votes["US"] > self.votes["SI"] else "SI"


def _complete_environment(kwargs, table, reader):
    # "density = ..." alone means a constant fluid: fluid = "isa" or a density is the choice.
    if "density" in table and "fluid" not in table:
        kwargs["fluid"] = "constant"


def _complete_system(kwargs, table, reader):
    kwargs.setdefault("name", reader.default_name)
    kwargs.setdefault("display_units", reader.display_units())


_COMPLETIONS = {Environment: _complete_environment, TetheredSystem: _complete_system}


def _read_table(cls, table, path, reader):
    """A model object of class ``cls`` from a TOML table at ``path``."""
    if cls is Curve:
        return _read_curve(table, path, reader)
    keys = _keys(cls)
    _check_table(table, path, keys)
    kwargs = {}
    for name, key in keys.items():
        if name in table:
            kwargs[name] = _read_value(key, table[name], _join(path, name), reader)
        elif key.required:
            raise CaseError(_join(path, name), None, "required: " + _describe(key))
    if cls in _COMPLETIONS:
        _COMPLETIONS[cls](kwargs, table, reader)
    return _construct(cls, kwargs, path, reader)


def _check_table(table, path, allowed):
    where = f"[{path}]" if path else "the top level"
    if not isinstance(table, dict):
        raise CaseError(path, table, f"a table with keys {', '.join(allowed)}")
    for name, value in table.items():
        if name not in allowed:
            raise CaseError(_join(path, name), value,
                            f"a key allowed at {where}: one of {', '.join(allowed)}"
                            + did_you_mean(name, allowed))


def _read_value(key, value, path, reader):
    if key.kind == "quantity":
        return reader.quantity(value, key.meta["unit"], path)
    if key.kind == "quantities":
        if not isinstance(value, list):
            raise CaseError(path, value, "a list of " + describe_quantity(key.meta["unit"]))
        return tuple(reader.quantity(v, key.meta["unit"], f"{path}[{k}]")
                     for k, v in enumerate(value))
    if key.kind == "section":
        return _read_table(key.cls, value, path, reader)
    if key.kind == "bodies":
        return read_bodies(value, path, lambda cls, t, p: _read_table(cls, t, p, reader))
    if key.kind == "lower_end":
        return read_lower_end(value, path, lambda cls, t, p: _read_table(cls, t, p, reader))
    if key.kind == "free_body":
        return _read_table(free_body_kind(value), value, path, reader)
    if key.kind == "grid":
        if not isinstance(value, list) or not all(isinstance(row, list) for row in value):
            raise CaseError(path, value, "a list of rows, each a list of numbers")
        return tuple(tuple(reader.quantity(v, "", f"{path}[{i}][{j}]")
                           for j, v in enumerate(row)) for i, row in enumerate(value))
    if key.kind == "choice":
        if not isinstance(value, str) or value not in key.meta["options"]:
            raise CaseError(path, value, _describe(key))
    elif key.kind == "integer":
        if not _integer_allowed(value, key.meta):
            raise CaseError(path, value, _describe(key))
    elif not isinstance(value, str):
        raise CaseError(path, value, "a string")
    return value


def _integer_allowed(value, meta):
    if isinstance(value, bool) or not isinstance(value, int):
        return False
    if "options" in meta:
        return value in meta["options"]
    low, high = meta.get("minimum"), meta.get("maximum")
    return (low is None or value >= low) and (high is None or value <= high)


def _allowed_keys(cls):
    return _CURVE_KEYS if cls is Curve else tuple(_keys(cls))


def _describe(key):
    """What ``key`` accepts, in words."""
    meta = key.meta
    if key.kind == "quantity":
        return describe_quantity(meta["unit"])
    if key.kind == "quantities":
        return "a list of " + describe_quantity(meta["unit"])
    if key.kind == "choice":
        return "one of " + ", ".join(repr(option) for option in meta["options"])
    if key.kind == "integer":
        if "options" in meta:
            return "an integer, one of " + ", ".join(str(option) for option in meta["options"])
        bounds = [f"{word} {meta[name]}" for word, name in (("from", "minimum"), ("to", "maximum"))
                  if meta.get(name) is not None]
        return " ".join(["an integer", *bounds])
    if key.kind == "section":
        return "a table with keys " + ", ".join(_allowed_keys(key.cls))
    if key.kind == "grid":
        return "a list of rows, each a list of numbers"
    return "a string"


def _construct(cls, kwargs, path, reader):
    """``cls(**kwargs)``, with the model's errors moved to the full path of the case file."""
    try:
        return cls(**kwargs)
    except CaseError as exc:
        field = relocate(exc.field, getattr(cls, "_section", ""), path)
        raise CaseError(field, reader.raw.get(field, exc.value), exc.allowed) from None


def _read_curve(table, path, reader):
    """A static coefficient curve: polynomial coefficients, or an (alpha, values) table."""
    _check_table(table, path, _CURVE_KEYS)
    kwargs = {"name": path}
    if "coefficients" in table:
        # coefficient k multiplies (alpha - alpha_ref)^k: its unit is rad^-k
        kwargs["coefficients"] = _read_list(
            table["coefficients"], f"{path}.coefficients", reader,
            unit=lambda k: f"rad^-{k}" if k else "")
    if "alpha_ref" in table:
        kwargs["alpha_ref"] = reader.quantity(table["alpha_ref"], "rad", f"{path}.alpha_ref")
    if "alpha" in table:
        kwargs["alpha"] = _read_list(table["alpha"], f"{path}.alpha", reader, unit=lambda k: "rad")
    if "values" in table:
        kwargs["values"] = _read_list(table["values"], f"{path}.values", reader,
                                      unit=lambda k: "")
    return _construct(Curve, kwargs, path, reader)


def _read_list(values, path, reader, unit):
    if not isinstance(values, list):
        raise CaseError(path, values, "a list, e.g. [0.0, 1.907]")
    return tuple(reader.quantity(v, unit(k), f"{path}[{k}]") for k, v in enumerate(values))


def case_from_dict(data, name=""):
    """A tethered system from the contents of a case file (a nested dict, as TOML gives).

    Parameters
    ----------
    data : dict
        Tables and keys as in a case file.
    name : str
        The name when ``data`` has none.

    Returns
    -------
    TetheredSystem

    Raises
    ------
    CaseError
        For unknown or missing keys and bad values, naming the full dotted path.
    """
    return _read_table(TetheredSystem, data, "", _Reader(name))


def load_case(name_or_path):
    """Read a case: a packaged case by name, or a TOML file.

    Parameters
    ----------
    name_or_path : str or os.PathLike
        The name of a packaged case (see :func:`list_cases`), e.g. ``"delaurier1972"``, or the
        path of a ``.toml`` file.

    Returns
    -------
    TetheredSystem
        Its ``display_units`` are ``"US"`` when the file's quantities are mostly in US
        customary units (ft, slug, lbf), unless the file sets ``display_units``.

    Raises
    ------
    CaseError
        For a missing file or unknown case name, TOML syntax errors (with the line), unknown or
        missing keys and bad values (with the full dotted path of the key).

    Examples
    --------
    >>> import tethercs as tc
    >>> case = tc.load_case("delaurier1972")
    >>> round(case.cable.length, 4)
    1219.2
    """
    source, text, stem = _locate(name_or_path)
    return case_from_dict(_parse_toml(text, source), name=stem)


def _locate(name_or_path):
    """(source label, text, default name) of a case given by name or path."""
    if isinstance(name_or_path, str) and _PACKAGED_NAME.match(name_or_path):
        resource = _cases_dir().joinpath(name_or_path + ".toml")
        if resource.is_file():
            return name_or_path, resource.read_text(encoding="utf-8"), name_or_path
        if not Path(name_or_path).exists():
            names = [name for name, _ in list_cases()]
            raise CaseError("case", name_or_path, "a packaged case (one of " + ", ".join(names)
                            + ") or the path of a .toml file" + did_you_mean(name_or_path, names))
    if not isinstance(name_or_path, (str, os.PathLike)):
        raise CaseError("case", name_or_path, "a packaged case name or the path of a .toml file")
    path = Path(name_or_path)
    return str(name_or_path), _read_limited(path), path.stem


def _read_limited(path):
    """The text of a case file: a regular file of at most MAX_CASE_BYTES, UTF-8 (BOM allowed).

    The file is opened without blocking and checked on its descriptor before anything is read,
    so a FIFO or a device never hangs the reader and a huge file is never loaded.
    """
    label = str(path)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)
    try:
        fd = os.open(path, flags)
    except FileNotFoundError:
        raise CaseError("case", label, "an existing .toml file") from None
    except OSError as exc:
        raise CaseError("case", label, f"a readable TOML file ({exc.strerror or exc})") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise CaseError("case", label, "a regular file (not a directory, FIFO or device)")
        if info.st_size > MAX_CASE_BYTES:
            raise CaseError("case", label, f"a case file of at most {MAX_CASE_BYTES} bytes, "
                            f"not {info.st_size}")
        data = _read_at_most(fd, MAX_CASE_BYTES + 1)
    except OSError as exc:
        raise CaseError("case", label, f"a readable TOML file ({exc.strerror or exc})") from None
    finally:
        os.close(fd)
    if len(data) > MAX_CASE_BYTES:  # it grew while being read
        raise CaseError("case", label, f"a case file of at most {MAX_CASE_BYTES} bytes")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise CaseError("case", label, f"a UTF-8 text file ({exc.reason} at byte "
                        f"{exc.start})") from None


def _read_at_most(fd, limit):
    chunks, size = [], 0
    while size < limit:
        chunk = os.read(fd, min(1 << 16, limit - size))
        if not chunk:
            break
        chunks.append(chunk)
        size += len(chunk)
    return b"".join(chunks)


def _parse_toml(text, source):
    text = text.removeprefix("\ufeff")
    _check_structure(text, source)
    try:
        return tomllib.loads(text)
    except RecursionError:
        raise CaseError(source, "nesting", f"arrays and tables nested at most {MAX_NESTING} "
                        "deep") from None
    except ValueError as exc:  # tomllib's own int() limit: over 4300 digits
        if not isinstance(exc, tomllib.TOMLDecodeError):
            raise CaseError(source, "a number", f"numbers of at most {MAX_NUMBER_DIGITS} "
                            "digits") from None
        message = str(exc)
        where = re.search(r"\(at (line \d+, column \d+)\)", message)
        reason = re.sub(r"\s*\(at [^)]*\)", "", message)
        raise CaseError(source, where.group(1) if where else "?",
                        f"valid TOML syntax: {reason}") from None


# Strings and comments of TOML text, to be blanked out before the structure is measured.
_STRINGS = re.compile(r'"""(?:[^\\]|\\.)*?"""|\'\'\'.*?\'\'\'|"(?:[^"\\\n]|\\.)*"|\'[^\'\n]*\''
                      r"|#[^\n]*", re.S)
_DOTTED = re.compile(r"(?<![\w-])(?:[\w-]+\s*\.\s*){%d,}" % MAX_KEY_PARTS)
_NUMBER_RUN = re.compile(r"[\d_]{%d,}" % (MAX_NUMBER_DIGITS + 1))


def _check_structure(text, source):
    """Limits a TOML parser does not enforce, measured outside strings and comments.

    tomllib takes time quadratic in the length of a dotted key and recurses once per level of
    nesting; a case file needs keys of a few names, nesting a few levels deep, numbers of a
    few digits.
    """
    bare = _STRINGS.sub(lambda m: "s" if m.group(0)[0] != "#" else "", text)
    if _DOTTED.search(bare):
        raise CaseError(source, "a dotted key", f"dotted keys of at most {MAX_KEY_PARTS} names")
    if _NUMBER_RUN.search(bare):
        raise CaseError(source, "a number", f"numbers of at most {MAX_NUMBER_DIGITS} digits")
    depth = deepest = 0
    for char in re.sub(r"[^\[\]{}]", "", bare):
        depth = depth + 1 if char in "[{" else depth - 1
        deepest = max(deepest, depth)
        if deepest > MAX_NESTING:
            raise CaseError(source, "nesting", f"arrays and tables nested at most {MAX_NESTING} "
                            "deep")


def _cases_dir():
    return resources.files("tethercs").joinpath("cases")


def list_cases():
    """The packaged cases.

    Returns
    -------
    list of (str, str)
        (name, description) of each packaged case, sorted by name; the name is what
        :func:`load_case` accepts.
    """
    found = []
    for entry in _cases_dir().iterdir():
        if entry.name.endswith(".toml") and entry.is_file():
            data = tomllib.loads(entry.read_text(encoding="utf-8"))
            found.append((entry.name[: -len(".toml")], str(data.get("description", ""))))
    return sorted(found)


# ----------------------------------------------------------------------------------------------
# Writing


def case_to_dict(sys):
    """The contents of the case file of a system, as a nested dict (see :func:`save_case`).

    Parameters
    ----------
    sys : TetheredSystem

    Returns
    -------
    dict
    """
    if not isinstance(sys, TetheredSystem):
        raise TypeError(f"case_to_dict() needs a TetheredSystem, not {type(sys).__name__}")
    return _write_table(sys, sys.display_units)


def _write_table(obj, system):
    if isinstance(obj, Curve):
        return _write_curve(obj, system)
    out = {}
    for name, key in _keys(type(obj)).items():
        value = getattr(obj, name)
        # display_units is inferred on reading: US quantities are written as US strings.
        if value is None or name == "display_units" or (not key.required
                                                        and value == key.default):
            continue
        if key.kind == "quantity":
            out[name] = _write_quantity(value, key.meta["unit"], system)
        elif key.kind == "quantities":
            out[name] = [_write_quantity(v, key.meta["unit"], system) for v in value]
        elif key.kind == "grid":
            out[name] = [list(row) for row in value]
        elif key.kind == "section":
            out[name] = _write_table(value, system)
        elif key.kind == "bodies":
            out[name] = [_write_table(b, system) for b in value]
        elif key.kind in ("lower_end", "free_body"):
            out[name] = _write_table(value, system)
        else:
            out[name] = value
    return out


def _write_quantity(value, unit, system):
    """A number in SI, or in the US system a string with its unit that reads back exactly."""
    if system == "US" and unit:
        return quantity_text(value, unit, "US")
    return float(value)


def _write_curve(curve, system):
    out = {}
    if curve.coefficients:
        out["coefficients"] = list(curve.coefficients)
    if curve.alpha_ref != 0.0:
        out["alpha_ref"] = _write_quantity(curve.alpha_ref, "rad", system)
    if curve.alpha:
        out["alpha"] = [_write_quantity(a, "rad", system) for a in curve.alpha]
    if curve.values:
        out["values"] = list(curve.values)
    return out


def save_case(sys, path, *, comments=()):
    """Write a system as a TOML case file that :func:`load_case` reads back to an equal system.

    In a system whose ``display_units`` are ``"US"`` the quantities are written in ft, slug,
    lbf, deg (strings that parse back to exactly the same floats); otherwise as SI numbers
    (angles in rad). Keys whose values equal the model's defaults are left out.

    Parameters
    ----------
    sys : TetheredSystem
    path : str or os.PathLike
        The file to write (replaced if it exists, atomically: under a temporary name, then
        renamed).
    comments : sequence of str, optional
        Lines written first, as TOML comments (a record of where the case came from).

    Returns
    -------
    pathlib.Path
        The path written.
    """
    from .files import write_text

    record = "".join(f"# {line}\n" for line in comments)
    return write_text(Path(path), record + _HEADER + tomli_w.dumps(case_to_dict(sys)))
