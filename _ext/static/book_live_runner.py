"""The Python side of the live book's lean explorer runner (``book_live_worker.js``).

The worker (Pyodide in a Web Worker, no JupyterLab, no IPython kernel) runs this file once, then
calls :func:`start` with an explorer cell's code and :func:`set_value` for every control the
reader moves. Both return plain data (a dict of str, numbers, lists and the PNG bytes) that the
worker posts to the page, where ``book_live.js`` draws the controls as HTML inputs and shows the
figure. The explorer is the :class:`mechanics.widgets.Explorer` the cell's last expression gives
(or the last one it defines): its ipywidgets controls keep their min, max, step and value without
any widget front end (``comm`` gives a dummy comm outside a kernel), setting a control's ``value``
runs the explorer's own observer, and its ``image`` holds the new PNG.

The lean runner loads no IPython: ipywidgets imports ``IPython.get_ipython`` (and
``IPython.display`` in its output widget), so a minimal stand-in module (:func:`ipython_stub`)
is installed when IPython is not available. Errors come back as a short message, never a
traceback. The file also runs under CPython (``tests/test_live_runner.py``).
"""

from __future__ import annotations

import ast
import html
import os
import sys
import types

if sys.platform == "emscripten":   # in the browser's worker (no DOM): the plain raster backend; never set
    os.environ.setdefault("MPLBACKEND", "agg")  # under CPython, where importing this would leak into child kernels

#: The explorers started in this Python, by the page's key (oldest first). One Python serves every
#: page of the book open in the browser (a shared worker), so a page's keys carry a token of the page.
EXPLORERS: dict = {}
#: At most this many explorers are kept: a page that went away without saying so (:func:`release`)
#: loses its oldest explorers first.
MAX_EXPLORERS = 12


def ipython_stub() -> bool:
    """Install a minimal ``IPython`` module when the real one is not importable; return whether it did.

    ipywidgets needs ``IPython.get_ipython`` (``None``: no kernel, so no comm target is registered),
    ``IPython.display.display`` / ``clear_output`` and ``IPython.core.interactiveshell.InteractiveShell``
    (used only by the Output widget inside a kernel).
    """
    try:
        import IPython  # noqa: F401
        return False
    except ImportError:
        pass

    def get_ipython():
        return None

    def display(*objs, **kwargs):
        for obj in objs:
            print(repr(obj))

    def clear_output(wait=False):
        return None

    class InteractiveShell:
        @classmethod
        def initialized(cls):
            return False

    class HTML:
        def __init__(self, data=None):
            self.data = data

    root = types.ModuleType("IPython")
    root.__doc__ = "Stand-in for IPython in the live book's lean runner (no kernel)."
    root.get_ipython = get_ipython
    root.version_info = (0, 0, 0)
    disp = types.ModuleType("IPython.display")
    disp.display, disp.clear_output, disp.HTML = display, clear_output, HTML
    core = types.ModuleType("IPython.core")
    shell = types.ModuleType("IPython.core.interactiveshell")
    shell.InteractiveShell = InteractiveShell
    root.display, root.core, core.interactiveshell = disp, core, shell
    sys.modules.update({"IPython": root, "IPython.display": disp, "IPython.core": core,
                        "IPython.core.interactiveshell": shell})
    return True


def _is_explorer(obj) -> bool:
    return all(hasattr(obj, a) for a in ("controls", "image", "message", "refresh", "values"))


def _find_explorer(result, namespace):
    if _is_explorer(result):
        return result
    for value in reversed(list(namespace.values())):
        if _is_explorer(value):
            return value
    return None


def error_message(exc: BaseException) -> str:
    """One line for the reader: what stopped the explorer (no traceback)."""
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}".rstrip(": ")


def missing_module(exc: BaseException) -> str | None:
    """The top-level module a ``ModuleNotFoundError`` is about (the worker loads its package and retries)."""
    if isinstance(exc, ModuleNotFoundError) and exc.name:
        return exc.name.split(".")[0]
    return None


def control(name: str, w) -> dict:
    """What the page needs to draw control ``w``: kind, label, value, and its range or options."""
    cls = type(w).__name__
    out = {"name": name, "label": str(getattr(w, "description", "") or name), "type": cls,
           "disabled": bool(getattr(w, "disabled", False))}
    options = getattr(w, "options", None)
    if options is not None and hasattr(w, "index"):
        labels = list(getattr(w, "_options_labels", None) or [str(o[0] if isinstance(o, tuple) else o)
                                                               for o in options])
        out.update(kind="select", options=[str(x) for x in labels], index=w.index,
                   readout=str(labels[w.index]) if w.index is not None else "")
    elif isinstance(w.value, bool):
        out.update(kind="checkbox", value=bool(w.value), readout="")
    elif cls == "FloatLogSlider":
        out.update(kind="log", base=float(w.base), min=float(w.min), max=float(w.max),
                   step=float(w.step) if w.step else None, value=float(w.value),
                   readout=format(w.value, w.readout_format))
    elif hasattr(w, "min") and hasattr(w, "max"):
        integer = isinstance(w.value, int)
        step = getattr(w, "step", None)
        fmt = getattr(w, "readout_format", "d" if integer else ".2f")
        out.update(kind="range", min=w.min, max=w.max, step=step, value=w.value, integer=integer,
                   readout=format(w.value, fmt))
    elif isinstance(w.value, (int, float)):
        out.update(kind="number", value=w.value, integer=isinstance(w.value, int), readout=str(w.value))
    else:
        out.update(kind="text", value=str(w.value), readout=str(w.value))
    return out


def state(key: str, *, image: bool = True) -> dict:
    """Controls, message and (``image``) the PNG bytes of the explorer ``key``."""
    explorer = EXPLORERS[key]
    return {"key": key, "controls": [control(n, w) for n, w in explorer.controls.items()],
            "message": str(explorer.message.value or ""), "png": bytes(explorer.image.value or b"") if image else None,
            "n_updates": int(getattr(explorer, "n_updates", 0))}


def start(key: str, code: str) -> dict:
    """Run an explorer cell's ``code`` in a fresh namespace; keep its explorer under ``key``.

    Returns :func:`state` with ``ok=True``, or ``ok=False`` and ``error`` (one line) when the code
    raises or makes no explorer, and ``missing`` when the error is a module not loaded yet.
    """
    ipython_stub()
    namespace = {"__name__": "__main__"}
    try:
        tree = ast.parse(code, "<explorer>", "exec")
        last = None
        if tree.body and isinstance(tree.body[-1], ast.Expr):
            last = ast.Expression(tree.body.pop().value)
        exec(compile(tree, "<explorer>", "exec"), namespace)
        result = eval(compile(last, "<explorer>", "eval"), namespace) if last is not None else None
        explorer = _find_explorer(result, namespace)
        if explorer is None:
            return {"key": key, "ok": False, "error": "this cell makes no explorer", "missing": None}
    except BaseException as exc:  # noqa: BLE001 - every failure becomes a message in the page
        return {"key": key, "ok": False, "error": error_message(exc), "missing": missing_module(exc)}
    EXPLORERS.pop(key, None)
    EXPLORERS[key] = explorer
    while len(EXPLORERS) > MAX_EXPLORERS:
        release([next(iter(EXPLORERS))])
    return {**state(key), "ok": True}


def release(keys) -> int:
    """Forget the explorers ``keys`` (a page that is closed or left); close their figures.

    Returns how many were released; unknown keys are ignored.
    """
    n = 0
    for key in list(keys):
        explorer = EXPLORERS.pop(str(key), None)
        if explorer is None:
            continue
        n += 1
        figure = getattr(explorer, "figure", None)
        if figure is not None:
            try:
                import matplotlib.pyplot as plt
                plt.close(figure)
            except Exception:  # noqa: BLE001 - a figure not known to pyplot needs no closing
                pass
    return n


def set_value(key: str, name: str, value) -> dict:
    """Set control ``name`` of explorer ``key`` to ``value`` (the explorer recomputes); return :func:`state`.

    ``value`` is the page's: a number for a slider (the exponent for a log slider), a bool for a
    checkbox, the option's index for a dropdown. A failure of the explorer's update (other than the
    ``ValueError`` it shows itself as "Not possible") comes back as the message.
    """
    explorer = EXPLORERS[key]
    w = explorer.controls[name]
    before = getattr(explorer, "n_updates", None)
    try:
        if hasattr(w, "index") and getattr(w, "options", None) is not None:
            w.index = int(value)
        elif isinstance(w.value, bool):
            w.value = bool(value)
        elif type(w).__name__ == "FloatLogSlider":
            w.value = float(w.base) ** float(value)
        elif isinstance(w.value, int):
            w.value = int(round(float(value)))
        elif isinstance(w.value, float):
            w.value = float(value)
        else:
            w.value = value
    except BaseException as exc:  # noqa: BLE001
        out = state(key, image=False)
        out["message"] = ('<span style="color:#b00020"><b>The explorer stopped:</b> '
                          f"{html.escape(error_message(exc))}</span>")
        return {**out, "ok": False}
    changed = getattr(explorer, "n_updates", None) != before
    return {**state(key, image=changed), "ok": True}
