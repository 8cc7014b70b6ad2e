"""Byte-compile the live book's wheels for a faster start (run by Python inside Pyodide, at build time).

The wheels of the Pyodide distribution and the pure-Python wheels from PyPI hold Python source
only, so every new browser kernel compiles, in WebAssembly, every module it imports (IPython,
numpy, scipy, matplotlib, sympy, ...): on a 2-core machine that was about half of the time from
the click to a working explorer. :func:`repack_wheel` rewrites a wheel with its modules compiled
to bytecode by the interpreter that will run them (the build runs this file in Pyodide itself,
under Node.js, see ``pyodide_repack.mjs``, so the bytecode is exactly Pyodide's Python 3.12):

* ``sourceless`` (third-party packages): each ``m.py`` becomes ``m.pyc`` in its place, as in
  Pyodide's own ``py-compile`` step (smaller than shipping both);
* ``keep_source`` (``mechanics``, which readers may want to read with ``??``): the source stays
  and the bytecode goes to ``__pycache__/m.cpython-312.pyc``;
* the bytecode is "unchecked hash-based" (PEP 552): it is used without looking at the source's
  modification time, which the unpacking in the browser does not preserve;
* ``tests/`` folders are left out (nothing imports them; they were a fifth of the download), and
  so are the few data files of :data:`DROPPED`;
* ``extra`` files can be added (the matplotlib font list, so that matplotlib does not rebuild it
  in every new kernel);
* the ``RECORD`` is rewritten to match, and every entry gets a fixed date, so that the same input
  gives the same bytes (and sha256) on every build.

The inputs are checked (against the official ``pyodide-lock.json`` or their pinned PyPI hash)
before this runs; the site's own lockfile lists the sha256 of the repacked wheels.
"""

from __future__ import annotations

import base64
import hashlib
import importlib.util
import io
import sys
import warnings
import zipfile

#: Bump when the repacking changes (it is part of the cache key of a repacked wheel).
REPACK_VERSION = 2

#: The date every entry of a repacked wheel gets (the earliest a zip file can hold).
FIXED_DATE = (1980, 1, 1, 0, 0, 0)


#: Data files left out besides ``tests/``: the sample images of the deprecated ``scipy.misc.face``,
#: ``ascent`` and ``electrocardiogram`` (1.9 MB of the download; nothing in the book loads them).
DROPPED = ("scipy/misc/face.dat", "scipy/misc/ascent.dat", "scipy/misc/ecg.dat")


def _left_out(name: str) -> bool:
    return "/tests/" in "/" + name or name in DROPPED


def _record_line(name: str, data: bytes) -> str:
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode("ascii")
    return f"{name},sha256={digest},{len(data)}"


def compile_source(source: bytes, filename: str) -> bytes:
    """The unchecked-hash pyc of ``source``, for the running interpreter."""
    from importlib._bootstrap_external import _code_to_hash_pyc  # the stdlib's own pyc writer

    with warnings.catch_warnings():              # e.g. "invalid escape sequence" in third-party tests
        warnings.simplefilter("ignore", SyntaxWarning)
        code = compile(source, filename, "exec", dont_inherit=True)
    return bytes(_code_to_hash_pyc(code, importlib.util.source_hash(source), checked=False))


def repack_wheel(data: bytes, *, keep_source: bool = False, extra: dict[str, bytes] | None = None) -> bytes:
    """The wheel ``data`` with its modules byte-compiled (see the module docstring).

    Parameters
    ----------
    data : bytes
        The wheel (a zip file).
    keep_source : bool
        Keep each ``.py`` and put its bytecode in ``__pycache__`` (otherwise the ``.pyc`` replaces it).
    extra : dict of str to bytes, optional
        Files to add, by path inside the wheel.

    Returns
    -------
    bytes
        The new wheel. A module that does not compile (a Python 2 example file, say) stays source.
    """
    tag = sys.implementation.cache_tag
    files: list[tuple[str, bytes]] = []
    record_name = None
    with zipfile.ZipFile(io.BytesIO(data)) as zin:
        for info in zin.infolist():
            name = info.filename
            if info.is_dir() or _left_out(name):
                continue
            if name.endswith(".dist-info/RECORD"):
                record_name = name
                continue
            body = zin.read(info)
            if name.endswith(".py") and ".dist-info/" not in name and ".data/" not in name:
                try:
                    pyc = compile_source(body, name)
                except (SyntaxError, ValueError):
                    files.append((name, body))
                    continue
                if keep_source:
                    head, _, stem = name.rpartition("/")
                    cached = f"{head}/__pycache__/{stem[:-3]}.{tag}.pyc" if head else f"__pycache__/{stem[:-3]}.{tag}.pyc"
                    files += [(name, body), (cached, pyc)]
                else:
                    files.append((name[:-3] + ".pyc", pyc))
            else:
                files.append((name, body))
    for name, body in sorted((extra or {}).items()):
        files.append((name, body))
    if record_name is None:
        raise ValueError("not a wheel: no .dist-info/RECORD")
    record = "\n".join([_record_line(n, b) for n, b in files] + [f"{record_name},,", ""]).encode()
    files.append((record_name, record))
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as zout:
        for name, body in files:
            info = zipfile.ZipInfo(name, FIXED_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zout.writestr(info, body, compresslevel=9)
    return out.getvalue()


def repack_files(jobs: list[dict]) -> list[dict]:
    """Repack each job ``{"src", "dst", "keep_source", "extra": {path: file}}``; return sizes."""
    done = []
    for job in jobs:
        with open(job["src"], "rb") as f:
            data = f.read()
        extra = {}
        for inner, path in (job.get("extra") or {}).items():
            with open(path, "rb") as f:
                extra[inner] = f.read()
        new = repack_wheel(data, keep_source=job.get("keep_source", False), extra=extra)
        with open(job["dst"], "wb") as f:
            f.write(new)
        done.append({"dst": job["dst"], "before": len(data), "after": len(new)})
    return done
