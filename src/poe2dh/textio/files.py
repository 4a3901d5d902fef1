"""The one door every file goes through: bounded reads, strict JSON and XML, atomic writes."""

from __future__ import annotations

import errno
import json
import math
import os
import re
import stat
import sys
import tempfile

from poe2dh.errors import InputError
from poe2dh.textio.encoding import check_declared_encoding, check_strings, check_text  # noqa: F401 (the door's)


def write_stdout(text: str) -> None:
    """Text to stdout with non-printable characters escaped (names from a file must not drive the terminal).

    Flushed here, so a full disk or a closed stdout is an InputError now (BrokenPipeError, the reader
    going away, is left to the caller: a quiet exit), not a failure of the interpreter's final flush."""
    from poe2dh.textio.escape import terminal

    if sys.stdout is None:
        raise InputError("stdout: cannot write: it is closed")
    try:
        sys.stdout.write(terminal(text))
        sys.stdout.flush()
    except BrokenPipeError:
        raise
    except (OSError, ValueError) as e:  # ValueError: a closed file object
        silence_stdout()
        raise InputError(f"stdout: cannot write: {getattr(e, 'strerror', None) or e}") from None


def silence_stdout() -> None:
    """Point stdout at devnull (what is buffered is dropped) so the interpreter's final flush cannot fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # stdout is not a real file (captured in tests)
        pass


#: Temporary files write_output has given a name and not yet renamed: removed by the CLI's signal handlers.
#: With O_TMPFILE (Linux) a file has no name while it is written: only the instant between linking it in
#: and renaming it over an existing file (--force) has one.
_TEMPORARIES: set = set()


def remove_temporaries() -> None:
    """Unlink every temporary file still pending (from a signal handler: no exceptions)."""
    for tmp in list(_TEMPORARIES):
        try:
            os.unlink(tmp)
        except OSError:
            pass
        _TEMPORARIES.discard(tmp)


def check_output(path: str, inputs: tuple = (), force: bool = False, within: str | None = None) -> tuple[str, str]:
    """(target, its folder) if path may be written; InputError otherwise.

    A symlink's target is what gets written (the link stays).  Commands writing several files
    check them all first (and check_distinct), so a refusal leaves no file half the set.
    ``within`` (a batch's -o FOLDER): the target must lie in that folder after links, and be a
    regular file or nothing, so a link planted there never sends a write outside it.
    """
    from poe2dh.errors import InputError

    target = os.path.abspath(path)
    if within is not None:
        real, folder = os.path.realpath(target), os.path.realpath(within)
        if os.path.dirname(real) != folder:
            raise InputError(f"{path}: a symbolic link to {real}, outside the output folder {within}; a batch "
                             "writes only inside its folder (remove the link, or write elsewhere)")
        if os.path.exists(real) and not os.path.isfile(real):
            raise InputError(f"{path}: not a regular file; a batch writes only regular files into its folder")
        target = real
    elif not _is_special(target):
        target = os.path.realpath(target)
    for src in inputs:
        if src and os.path.exists(src) and os.path.exists(target) and os.path.samefile(src, target):
            raise InputError(f"{path}: refusing to overwrite the input file")
    folder = os.path.dirname(target) or "."
    if not os.path.isdir(folder):
        raise InputError(f"{path}: folder {folder} does not exist")
    if os.path.isdir(target):
        raise InputError(f"{path}: is a directory")
    if _is_special(target):
        return target, folder
    if os.path.exists(target) and not force:
        raise InputError(f"{path}: exists; pass --force to replace it")
    return target, folder


def _is_special(target: str) -> bool:
    """A device, FIFO or socket (/dev/null, /dev/stdout, a pipe), or anything under /dev or /proc (a shell's
    redirection behind /dev/stdout): written into, never replaced by a file."""
    import stat

    if target.startswith(("/dev/", "/proc/")) and os.path.exists(target):
        return True
    try:
        mode = os.stat(target).st_mode
    except OSError:
        return False
    return not stat.S_ISREG(mode) and not stat.S_ISDIR(mode)


def check_distinct(paths) -> None:
    """InputError if two of the output paths name the same file (after links and '..'): the second
    would silently replace the first."""
    from poe2dh.errors import InputError

    seen = {}
    for p in filter(None, paths):
        key = os.path.realpath(p)
        if key in seen:
            raise InputError(f"{p}: the same file as {seen[key]}; give each output its own path")
        seen[key] = p


def write_output(path: str | None, text: str, inputs: tuple = (), force: bool = False,
                 within: str | None = None) -> None:
    """Text to stdout, or atomically to path: an anonymous file (O_TMPFILE) linked into place when it is
    complete, or where the system lacks it a temporary file in the same folder, then renamed.

    Never overwrites an input file; replaces an existing file only with force; ``within``: see check_output.
    """
    from poe2dh.errors import InputError

    if path is None or path == "-":
        if isinstance(text, bytes):
            raise InputError("binary output (an image) needs -o FILE")
        write_stdout(text)
        return
    target, folder = check_output(path, inputs, force, within)
    data = _encoded(text, path)
    if _is_special(target):
        try:
            with open(target, "wb") as fh:
                fh.write(data)
        except OSError as e:
            raise InputError(f"{path}: cannot write: {e.strerror or e}") from None
        return
    try:
        if not _write_anonymous(folder, target, data):
            _write_named(folder, target, data)
    except OSError as e:  # disk full, permissions: the user's environment, not a bug
        raise InputError(f"{path}: cannot write: {e.strerror or e}") from None


def _encoded(text, path: str) -> bytes:
    """bytes (an image) as they are; text as UTF-8, or InputError if it holds a lone surrogate (no UTF-8 file
    can: the writers escape names, so this is a safety net, before any file exists)."""
    if isinstance(text, bytes):
        return text
    try:
        return text.encode("utf-8")
    except UnicodeEncodeError as e:
        raise InputError(f"{path}: cannot write: the output holds a lone surrogate (\\u{ord(text[e.start]):04x}) "
                         f"at character {e.start}, which UTF-8 cannot hold") from None


def _file_mode() -> int:
    """The mode a plain open() gives a new file: 0666 less the umask."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def _write_anonymous(folder: str, target: str, data: bytes) -> bool:
    """data into target through an O_TMPFILE file (Linux): it has no name until it is complete, so an
    interrupt or a kill at any moment leaves nothing; False where the system or file system lacks it."""
    flag = getattr(os, "O_TMPFILE", 0)
    if not flag or not os.path.isdir("/proc/self/fd"):
        return False
    try:
        fd = os.open(folder, flag | os.O_WRONLY | getattr(os, "O_CLOEXEC", 0), 0o666)
    except OSError as e:
        if e.errno in (errno.EOPNOTSUPP, errno.EISDIR, errno.EINVAL, errno.ENOENT):  # not supported here
            return False
        raise
    dfd = None
    try:
        with os.fdopen(fd, "wb", closefd=False) as fh:
            fh.write(data)
        dfd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
        name = os.path.basename(target)
        proc = f"/proc/self/fd/{fd}"
        # linkat(..., AT_SYMLINK_FOLLOW) through /proc: dir fds make os.link call linkat, not link(2).
        if not os.path.lexists(target):
            try:
                os.link(proc, name, src_dir_fd=dfd, dst_dir_fd=dfd, follow_symlinks=True)
                return True
            except FileExistsError:
                pass
            except OSError as e:
                if e.errno in (errno.ENOENT, errno.EXDEV, errno.EPERM):  # /proc hidden or linkat refused
                    return False
                raise
        # Replacing a file (--force): link under a temporary name, rename over it; the name lives two calls.
        tmp = os.path.join(folder, f".poe2dh-{os.getpid()}-{os.urandom(4).hex()}")
        _TEMPORARIES.add(tmp)
        try:
            os.link(proc, os.path.basename(tmp), src_dir_fd=dfd, dst_dir_fd=dfd, follow_symlinks=True)
            os.replace(os.path.basename(tmp), name, src_dir_fd=dfd, dst_dir_fd=dfd)
        finally:
            _discard(tmp)
        return True
    finally:
        os.close(fd)
        if dfd is not None:
            os.close(dfd)


def _write_named(folder: str, target: str, data: bytes) -> None:
    """data into target through a named temporary file in its folder, renamed into place (where O_TMPFILE
    is not available); the CLI's signal handlers remove the temporary file."""
    fd, tmp = tempfile.mkstemp(prefix=".poe2dh-", dir=folder)
    _TEMPORARIES.add(tmp)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.chmod(tmp, _file_mode())  # mkstemp creates 0600
        os.replace(tmp, target)
    finally:
        _discard(tmp)


def _discard(tmp: str) -> None:
    """tmp no longer pending: unlinked if it is still there (an error, an interrupt), forgotten."""
    try:
        os.unlink(tmp)
    except OSError:  # renamed into place already, or never linked
        pass
    _TEMPORARIES.discard(tmp)


#: Files larger than this are refused before parsing (a robot description is kilobytes).
MAX_BYTES = 16 * 1024 * 1024


def check_regular(path: str) -> None:
    """InputError unless path is a regular file (after links): a FIFO, device or socket may block or never
    end, so it is never opened as a model, include or mesh.  Checked with stat, before any open."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e.strerror}") from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError(f"{path}: is a directory, expected a file")
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"{path}: not a regular file ({_KIND.get(stat.S_IFMT(st.st_mode), 'a special file')})")


_KIND = {stat.S_IFIFO: "a FIFO", stat.S_IFCHR: "a character device", stat.S_IFBLK: "a block device",
         stat.S_IFSOCK: "a socket"}


def read_bytes(path: str) -> bytes:
    """At most MAX_BYTES of a regular file; InputError (naming the file) if missing, a directory, special or too big.

    Opened non-blocking and checked again on the open file: a FIFO put in the file's place after the
    stat check must not block the open (and is refused like any other special file)."""
    check_regular(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e.strerror}") from None
    with os.fdopen(fd, "rb") as fh:
        try:
            st = os.fstat(fd)
            if not stat.S_ISREG(st.st_mode):
                raise InputError(f"{path}: not a regular file ({_KIND.get(stat.S_IFMT(st.st_mode), 'a special file')})")
            if st.st_size > MAX_BYTES:
                raise InputError(f"{path}: file is {st.st_size} bytes, over the {MAX_BYTES} byte limit")
            data = fh.read(MAX_BYTES + 1)
        except OSError as e:
            raise InputError(f"{path}: cannot read: {e.strerror}") from None
    if len(data) > MAX_BYTES:
        raise InputError(f"{path}: file is over the {MAX_BYTES} byte limit")
    return data


def read_text(path: str) -> str:
    """The file's UTF-8 text; InputError (naming the file) if missing, a directory, special, too big, binary,
    not UTF-8, or declaring another encoding than its bytes have."""
    return decode_text(read_bytes(path), path)


def decode_text(data: bytes, where: str) -> str:
    """At most MAX_BYTES of UTF-8 text, not empty, no NUL bytes, no encoding declaration its bytes contradict;
    InputError naming where otherwise."""
    if len(data) > MAX_BYTES:
        raise InputError(f"{where}: input is over the {MAX_BYTES} byte limit")
    # Trailing NULs are a C string's terminator some writers leave in (urdfdom reads such files);
    # a NUL anywhere else is binary data.
    data = data.rstrip(b"\0")
    if not data.strip():
        raise InputError(f"{where}: file is empty")
    if b"\0" in data:
        raise InputError(f"{where}: binary data (a NUL byte at byte {data.index(0)}), expected a text file")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise InputError(f"{where}: not UTF-8 text (byte {e.start})") from None
    check_declared_encoding(data, text, where)
    return text


def _no_constant(name):
    raise InputError(f"JSON literal {name} is not a number poe2dh accepts")


def _unique_keys(pairs):
    """JSON objects with a key given twice are refused: which one a reader keeps is arbitrary."""
    out = {}
    for k, v in pairs:
        if k in out:
            raise InputError(f"JSON key {k!r} appears twice in one object")
        out[k] = v
    return out


def parse_json(text: str, path: str):
    """Strict JSON: NaN/Infinity literals (which Python's json accepts) are refused, and keys or strings holding
    a NUL or a lone surrogate (check_strings)."""
    try:
        doc = json.loads(text, parse_constant=_no_constant, object_pairs_hook=_unique_keys, parse_int=json_int)
    except json.JSONDecodeError as e:
        raise InputError(f"{path}:{e.lineno}: invalid JSON: {e.msg}") from None
    except InputError as e:
        raise InputError(f"{path}: {e}") from None
    except RecursionError:
        raise InputError(f"{path}: JSON nested too deeply") from None
    except ValueError as e:  # Python's own limits (integer digits)
        raise InputError(f"{path}: invalid JSON: {str(e).splitlines()[0]}") from None
    return check_strings(doc, path)


def dumps(doc: dict) -> str:
    """JSON text with full float64 precision (Python's repr round-trips)."""
    def check(x):
        if isinstance(x, float) and not math.isfinite(x):
            raise InputError("refusing to write NaN/inf to JSON")
    _walk(doc, check)
    return json.dumps(doc, indent=2) + "\n"


def _walk(x, f):
    if isinstance(x, dict):
        for v in x.values():
            _walk(v, f)
    elif isinstance(x, list):
        for v in x:
            _walk(v, f)
    else:
        f(x)


_DOCTYPE = re.compile(r"<!DOCTYPE\b[^>\[]*(\[|\bSYSTEM\b|\bPUBLIC\b)", re.IGNORECASE)


_ENTITY = re.compile(r"<!ENTITY\b", re.IGNORECASE)


def refuse_entities(text: str, where: str) -> None:
    """Refuse a DOCTYPE with an internal subset or an external DTD, and any entity declaration.

    Checked on the whole text before any XML parser runs: lxml (yourdfpy's
    parser) expands internal entities by default, ElementTree too, and
    Pinocchio's parser ignores DOCTYPEs, so the same file would mean different
    things to each; a URDF or MJCF never needs either.
    """
    if _ENTITY.search(text) or _DOCTYPE.search(text):
        raise InputError(f"{where}: DOCTYPE with entity declarations or external references is refused "
                         "(a robot model never needs them)")


#: The only numbers poe2dh reads from text: ASCII decimal, optional sign, fraction and exponent.  Python's
#: float() also takes '1_000', '１', '١٢٣', 'inf', 'nan' and surrounding whitespace; urdfdom and C's strtod
#: (what other tools read the same file with) do not, so neither do we.
NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")

#: Integer literals (JSON, YAML) longer than this are refused: 309 digits already overflow a float.
MAX_INT_DIGITS = 300


def is_number(text: str) -> bool:
    """True if text is an ASCII decimal number (NUMBER)."""
    return isinstance(text, str) and NUMBER.match(text) is not None


def number(text: str, where: str) -> float:
    """ASCII decimal text (NUMBER) -> a finite float; InputError naming where on anything else."""
    if not is_number(text):
        shown = text if len(text) <= 60 else text[:60] + "..."
        raise InputError(f"{where}: not a number: {shown!r}")
    x = float(text)
    if not math.isfinite(x):
        raise InputError(f"{where}: {text if len(text) <= 60 else text[:60] + '...'} is beyond the float range")
    return x


def json_int(text: str):
    """A JSON/YAML integer literal -> int; InputError if it has more than MAX_INT_DIGITS digits."""
    digits = len(text.lstrip("+-"))
    if digits > MAX_INT_DIGITS:
        raise InputError(f"an integer of {digits} digits (beyond the float range)")
    return int(text)
