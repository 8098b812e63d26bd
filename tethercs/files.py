"""Output files written safely: checked before the work, written atomically, never via a link.

Every file tethercs writes goes through this module. A target is checked before any work
starts (:func:`check_output`): its directory must exist, it must not be a symbolic link, a
directory or a device, and its extension must be one the writer knows. The data are then
written to a temporary file beside the target and renamed over it in one step
(:func:`atomic_path`, :func:`atomic_open`), so an interrupted or failed write leaves the
previous file intact and nothing half-written behind. A set of files (a report) is built in a
temporary directory inside its output directory and moved into place together
(:func:`staged_directory`).

Existing regular files are replaced; callers say so (:func:`check_output` tells them).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import stat
import tempfile
import threading
from pathlib import Path

from .errors import TethercsError

__all__ = ["OutputError", "check_output", "check_directory", "atomic_path", "atomic_open",
           "write_text", "save_figure", "staged_directory", "deferred_interrupt",
           "FIGURE_FORMATS"]


class OutputError(TethercsError, ValueError):
    """An output path that cannot or must not be written.

    Parameters
    ----------
    path : str or os.PathLike
        The path as given.
    problem : str
        What is wrong and what is allowed.
    option : str, optional
        The option or argument that gave the path.
    """

    def __init__(self, path, problem, option=None):
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{option + ' ' if option else ''}{str(path)!r}: {problem}")


# The image formats every figure may be saved in: those matplotlib writes with its own
# backends and Pillow (a matplotlib dependency), without LaTeX (pgf) or raw buffers.
FIGURE_FORMATS = (".png", ".pdf", ".svg", ".svgz", ".eps", ".ps", ".jpg", ".jpeg", ".tif",
                  ".tiff", ".webp")


def check_output(path, formats=None, *, option="path"):
    """Check that ``path`` can be written as a regular file, before any work is done.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write.
    formats : collection of str, optional
        Allowed extensions (with their dot, lower case), e.g. ``{".png", ".csv"}``.
    option : str
        The option or argument that gave the path, for the message.

    Returns
    -------
    exists : bool
        True when a regular file is already there (it will be replaced).

    Raises
    ------
    OutputError
        For an empty path, an extension not in ``formats``, a missing or unwritable
        directory, or a target that is a symbolic link, a directory or a device.
    """
    text = os.fspath(path)
    if not text.strip():
        raise OutputError(text, "an empty file name; give a file"
                          + (f" ending in {_choices(formats)}" if formats else ""), option)
    path = Path(text)
    if path.is_symlink():
        raise OutputError(text, "a symbolic link; tethercs writes only regular files and "
                          "does not follow links", option)
    if path.exists() and not path.is_file():
        raise OutputError(text, "not a regular file (a directory or a device); give the path "
                          "of a file to write", option)
    if formats is not None and path.suffix.lower() not in formats:
        got = f"the extension {path.suffix!r}" if path.suffix else "no extension"
        raise OutputError(text, f"{got}; allowed: {_choices(formats)}", option)
    directory = path.parent
    if not directory.is_dir():
        raise OutputError(text, f"the directory {str(directory)!r} does not exist", option)
    if not os.access(directory, os.W_OK | os.X_OK):
        raise OutputError(text, f"the directory {str(directory)!r} is not writable", option)
    return path.is_file()


def _choices(formats):
    return ", ".join(sorted(formats))


@contextlib.contextmanager
def atomic_path(path):
    """A temporary path beside ``path``, renamed over it when the block succeeds.

    The temporary file has the same extension as ``path`` (for writers that look at it). On
    an error or an interrupt inside the block it is removed and ``path`` is left as it was.

    Parameters
    ----------
    path : str or os.PathLike

    Yields
    ------
    pathlib.Path
        Where to write.
    """
    path = Path(path)
    if path.is_symlink() or (path.exists() and not path.is_file()):
        raise OutputError(path, "not a regular file: tethercs replaces only regular files")
    handle, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}-",
                                    suffix=f".tmp{path.suffix}")
    os.close(handle)
    temporary = Path(name)
    try:
        yield temporary
        os.chmod(temporary, _mode_for(path))
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


def _mode_for(path):
    """The permission bits of the file that is replaced, or the umask's default."""
    try:
        return stat.S_IMODE(path.stat().st_mode)
    except FileNotFoundError:
        mask = os.umask(0)  # the only way to read the umask: set it and put it back
        os.umask(mask)
        return 0o666 & ~mask


@contextlib.contextmanager
def atomic_open(path, mode="wb", **kwargs):
    """``open`` a temporary file beside ``path``; it replaces ``path`` when the block succeeds.

    Parameters
    ----------
    path : str or os.PathLike
    mode : {"wb", "w"}
    **kwargs
        Passed on to :func:`open` (e.g. ``encoding="utf-8"``, ``newline=""``).

    Yields
    ------
    file object
    """
    with atomic_path(path) as temporary:
        with open(temporary, mode, **kwargs) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())


def write_text(path, text):
    """Write UTF-8 text atomically.

    Parameters
    ----------
    path : str or os.PathLike
    text : str

    Returns
    -------
    pathlib.Path
    """
    with atomic_open(path, "w", encoding="utf-8", newline="") as handle:
        handle.write(text)
    return Path(path)


def save_figure(fig, path, **kwargs):
    """Save a matplotlib figure atomically, in the format its extension names.

    The format is passed explicitly, so matplotlib never adds an extension of its own.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or os.PathLike
        Ending in one of :data:`FIGURE_FORMATS`.
    **kwargs
        Passed on to ``Figure.savefig`` (e.g. ``dpi``).

    Returns
    -------
    pathlib.Path
    """
    path = Path(path)
    check_output(path, FIGURE_FORMATS)
    with atomic_open(path) as handle:
        fig.savefig(handle, format=path.suffix[1:].lower(), **kwargs)
    return path


def check_directory(directory, names, *, option="directory"):
    """Check that ``names`` can be written into ``directory``, before any work is done.

    Parameters
    ----------
    directory : str or os.PathLike
        Need not exist; its nearest existing ancestor must be a writable directory.
    names : iterable of str
        The files to be written into it.
    option : str
        The option that gave the directory, for the message.

    Returns
    -------
    list of str
        Those of ``names`` that exist and will be replaced.

    Raises
    ------
    OutputError
        When ``directory`` is not a directory, or one of ``names`` in it is a symbolic link,
        a directory or a device.
    """
    text = os.fspath(directory)
    if not text.strip():
        raise OutputError(text, "an empty directory name", option)
    directory = Path(text)
    if directory.exists() and not directory.is_dir():
        raise OutputError(text, "not a directory (a file or a device of that name exists)", option)
    existing = []
    for name in names:
        target = directory / name
        if target.is_symlink():
            raise OutputError(target, "a symbolic link inside the output directory; tethercs "
                              "writes only regular files there: remove the link or choose "
                              "another directory")
        if target.exists():
            if not target.is_file():
                raise OutputError(target, "not a regular file; tethercs writes only regular "
                                  "files into the output directory")
            existing.append(name)
    ancestor = next(p for p in (directory, *directory.parents) if p.exists() or p == Path(""))
    if not ancestor.is_dir() or not os.access(ancestor, os.W_OK | os.X_OK):
        raise OutputError(text, f"{str(ancestor)!r} is not a writable directory", option)
    return existing


@contextlib.contextmanager
def staged_directory(directory, names):
    """A temporary directory inside ``directory`` whose files are moved into it at the end.

    The files of the block are written into the temporary directory; when the block succeeds
    they are renamed into ``directory`` together (interrupts wait until all have moved). On
    an error or an interrupt the temporary directory is removed, and so is ``directory`` if
    it was created here and is empty: nothing half-written is left behind.

    Parameters
    ----------
    directory : str or os.PathLike
        Created (with its parents) when missing.
    names : iterable of str
        The only files the block may write; checked with :func:`check_directory`.

    Yields
    ------
    pathlib.Path
        The temporary directory.
    """
    names = tuple(names)
    check_directory(directory, names)
    directory = Path(directory)
    created = [p for p in (directory, *directory.parents) if not p.exists()]
    directory.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=directory, prefix=".tethercs-"))
    try:
        yield staging
        unexpected = sorted({p.name for p in staging.iterdir()} - set(names))
        if unexpected:
            raise OutputError(staging, f"unexpected files {unexpected}; allowed {list(names)}")
        check_directory(directory, names)  # nothing turned into a link while we worked
        with deferred_interrupt():
            for name in names:
                if (staging / name).is_file():
                    os.replace(staging / name, directory / name)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
        for path in created:  # innermost first; only those still empty
            with contextlib.suppress(OSError):
                if not any(path.iterdir()):
                    path.rmdir()


@contextlib.contextmanager
def deferred_interrupt():
    """Hold a SIGINT back until the block is done (in the main thread; elsewhere a no-op)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught = []
    previous = signal.signal(signal.SIGINT, lambda number, frame: caught.append(number))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt
