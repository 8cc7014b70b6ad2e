"""The byte-compiled wheels of the live book (``_ext/pyodide_repack.py``).

At build time the repacking runs in Pyodide itself (Python 3.12 under Node.js); here it runs in
this interpreter, which is enough to check what it does to a wheel: the modules become bytecode
that this interpreter imports without their source (or next to it, for ``keep_source``), the
``tests/`` folders go, extra files are added, the ``RECORD`` matches the new contents, and the same
input gives the same bytes. A package imported from the unpacked repack gives the same answers as
from its source.
"""

from __future__ import annotations

import base64
import hashlib
import io
import pathlib
import subprocess
import sys
import zipfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "_ext"))

import pyodide_repack  # noqa: E402

SOURCE = {
    "demo/__init__.py": "from .core import period\n__all__ = ['period']\n",
    "demo/core.py": ('"""Small-angle pendulum."""\nimport math\n\n'
                     'def period(length, g=9.81):\n    """Period in s."""\n    return 2 * math.pi * math.sqrt(length / g)\n'),
    "demo/tests/test_core.py": "from demo import period\n\ndef test():\n    assert period(1.0) > 0\n",
    "demo/data/table.txt": "1 2 3\n",
    "demo/py2_example.py": "print 'python 2'\n",
    "demo-1.0.dist-info/METADATA": "Metadata-Version: 2.1\nName: demo\nVersion: 1.0\n",
}


def make_wheel() -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        for name, text in SOURCE.items():
            zf.writestr(name, text)
        zf.writestr("demo-1.0.dist-info/RECORD", "".join(f"{n},,\n" for n in SOURCE))
    return buf.getvalue()


def run_from(folder: pathlib.Path, code: str) -> str:
    proc = subprocess.run([sys.executable, "-B", "-c", code], cwd=folder, capture_output=True, text=True,
                          timeout=60, env={"PYTHONPATH": str(folder), "PATH": ""})
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.strip()


def test_sourceless_repack_imports_and_keeps_answers(tmp_path):
    new = pyodide_repack.repack_wheel(make_wheel(), extra={"demo/fontlist.json": b"{}"})
    names = zipfile.ZipFile(io.BytesIO(new)).namelist()
    assert "demo/core.pyc" in names and "demo/__init__.pyc" in names
    assert "demo/core.py" not in names                        # the bytecode replaces the source
    assert not [n for n in names if "/tests/" in n]           # the test folder is left out
    assert "demo/py2_example.py" in names                     # what does not compile stays source
    assert "demo/data/table.txt" in names and "demo/fontlist.json" in names
    zipfile.ZipFile(io.BytesIO(new)).extractall(tmp_path)
    out = run_from(tmp_path, "import demo, demo.core as c; print(repr(demo.period(2.0)), c.__file__.endswith('.pyc'))")
    value, sourceless = out.split()
    assert float(value) == pytest.approx(2 * 3.141592653589793 * (2.0 / 9.81) ** 0.5, rel=1e-15)
    assert sourceless == "True"


def test_pyc_is_unchecked_hash_based():
    """PEP 552 flags 0b01: hash-based, source not checked (unpacking does not keep mtimes)."""
    pyc = pyodide_repack.compile_source(b"x = 1\n", "x.py")
    assert pyc[:4] == __import__("importlib.util").util.MAGIC_NUMBER
    assert int.from_bytes(pyc[4:8], "little") == 0b01


def test_keep_source_puts_bytecode_in_pycache(tmp_path):
    new = pyodide_repack.repack_wheel(make_wheel(), keep_source=True)
    names = zipfile.ZipFile(io.BytesIO(new)).namelist()
    tag = sys.implementation.cache_tag
    assert "demo/core.py" in names and f"demo/__pycache__/core.{tag}.pyc" in names
    zipfile.ZipFile(io.BytesIO(new)).extractall(tmp_path)
    # the source is there for readers (inspect.getsource) and the cached bytecode is what is run
    out = run_from(tmp_path, "import inspect, demo.core as c; print(inspect.getsource(c.period).split()[1], "
                             "c.__spec__.cached.endswith('.pyc'))")
    assert out == "period(length, True"


def test_record_matches_contents_and_repack_is_reproducible():
    new = pyodide_repack.repack_wheel(make_wheel())
    assert new == pyodide_repack.repack_wheel(make_wheel())   # same bytes, same sha256, on every build
    with zipfile.ZipFile(io.BytesIO(new)) as zf:
        record = zf.read("demo-1.0.dist-info/RECORD").decode().splitlines()
        listed = {}
        for line in record:
            name, digest, size = line.rsplit(",", 2)
            listed[name] = (digest, size)
        for name in zf.namelist():
            if name.endswith("RECORD"):
                assert listed[name] == ("", "")
                continue
            body = zf.read(name)
            want = "sha256=" + base64.urlsafe_b64encode(hashlib.sha256(body).digest()).rstrip(b"=").decode()
            assert listed[name] == (want, str(len(body))), name
        assert all(i.date_time == pyodide_repack.FIXED_DATE for i in zf.infolist())


def test_not_a_wheel_is_refused():
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        zf.writestr("a.py", "x = 1\n")
    with pytest.raises(ValueError, match="not a wheel"):
        pyodide_repack.repack_wheel(buf.getvalue())
