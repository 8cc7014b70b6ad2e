"""Background build of generated code, run as ``python -m mechanics._build_worker`` (private).

Arguments: ``PATH MODNAME NAME KERNELS MARKER STAMP``. Compiles the function ``NAME`` of the
generated module file ``PATH`` (imported as ``MODNAME``) and the package kernels ``KERNELS``
(comma-separated, e.g. ``dop853``) with numba, ``cache=True``, into the on-disk cache that the
calling process shares, then writes ``MARKER`` (containing ``STAMP``): the cache is complete.
On a machine with one CPU it runs at a lower priority (``nice`` 5), so that the interactive
process keeps most of it; with two or more it runs at normal priority on another CPU (at a lower
one, on a machine loaded by other work, it would hardly progress).
Started by :meth:`mechanics._codegen.GeneratedCode.start_build`; exit status 0 on success.
"""

from __future__ import annotations

import os
import sys


def main(argv) -> int:
    path, modname, name, kernels, marker, stamp = argv
    try:
        if (os.cpu_count() or 1) < 2:
            os.nice(5)
    except (AttributeError, OSError):  # pragma: no cover - no nice on this platform
        pass
    from mechanics import _codegen, _compiled

    _compiled._numba_helpers()
    module = _codegen._import_file(path, modname)
    _codegen._njit_cached(getattr(module, name))
    for k in filter(None, kernels.split(",")):
        _compiled.kernel(k)()
    tmp = f"{marker}.{os.getpid()}.tmp"
    with open(tmp, "w") as fh:
        fh.write(stamp + "\n")
    os.replace(tmp, marker)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
