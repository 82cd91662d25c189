"""Specialise a loop template for one kernel and import it (cached on disk).

A *loop template* is a Python module of numba loops that calls the kernel's
weight function under the name ``weight``, imported on a line that ends with
``# KERNEL-IMPORT``. :func:`load_loops` writes one copy of the template per
kernel into the cache directory, with that line importing the chosen kernel,
and imports it: the kernel is inlined into every loop (full speed for
third-party kernels), and numba's on-disk cache works across processes because
each copy is a file of its own. Built-in components and plugins use the same
function for their own templates (``load_loops(Path(__file__).with_name(...), sim.kernel)``).

A template may also hold a line ending with ``# FASTMATH-FLAGS`` that defines
``FASTMATH``, the LLVM fast-math flags of its parallel loops; with the
environment variable ``MPSFRAME_FASTMATH=0`` that line becomes
``FASTMATH = False`` (strict IEEE loops).
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import re
import sys
from pathlib import Path

from mpsframe._version import __version__

_CORE_TEMPLATE = Path(__file__).with_name("mps.py")
#: kernel-independent inline helpers every template may import; their source is part of the cache key
_HELPERS = Path(__file__).with_name("pairs.py")
_KERNEL_LINE = re.compile(r"^.*# KERNEL-IMPORT\s*$", re.MULTILINE)
_FASTMATH_LINE = re.compile(r"^FASTMATH = .*# FASTMATH-FLAGS\s*$", re.MULTILINE)
_loaded: dict = {}


def cache_dir() -> Path:
    """Directory of generated loop modules (``MPSFRAME_CACHE_DIR`` or ~/.cache/mpsframe)."""
    root = os.environ.get("MPSFRAME_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "mpsframe"
    )
    path = Path(root) / "generated"
    path.mkdir(parents=True, exist_ok=True)
    return path


def strict_math() -> bool:
    """True when ``MPSFRAME_FASTMATH`` switches the fast-math flags off."""
    return os.environ.get("MPSFRAME_FASTMATH", "1").strip().lower() in ("0", "false", "no", "off")


def _kernel_source(kernel) -> str:
    py = getattr(kernel.weight, "py_func", kernel.weight)
    try:
        return inspect.getsource(py)
    except (OSError, TypeError):
        return repr(py)


def load_loops(template, kernel):
    """Return the loop template ``template`` specialised for ``kernel`` (a :class:`Kernel`).

    Parameters
    ----------
    template : str or Path
        The template file (see the module docstring).
    kernel : Kernel
        The kernel whose weight function the loops inline.

    Returns
    -------
    module
        The generated module; one per (template, kernel, fast-math setting) and process.

    The module name carries a hash of the generated source, the package version,
    the shared helpers and the kernel's source, so a change of any of them gets
    fresh compiled code.
    """
    template = Path(template).resolve()
    module_name, func_name = kernel.import_path
    strict = strict_math()
    key = (str(template), module_name, func_name, strict)
    if key in _loaded:
        return _loaded[key]
    text = template.read_text()
    if not _KERNEL_LINE.search(text):
        raise RuntimeError(f"loop template {template} has no line ending with '# KERNEL-IMPORT'")
    if strict:
        text = _FASTMATH_LINE.sub("FASTMATH = False  # FASTMATH-FLAGS (MPSFRAME_FASTMATH=0)", text)
    source = _KERNEL_LINE.sub(f"from {module_name} import {func_name} as weight  # KERNEL-IMPORT", text, count=1)
    digest = hashlib.sha1((source + __version__ + _HELPERS.read_text() + _kernel_source(kernel)).encode()).hexdigest()[:12]
    safe = "".join(ch if ch.isalnum() else "_" for ch in f"{template.stem}_{module_name}_{func_name}")
    name = f"mpsframe_loops_{safe}_{digest}"
    path = cache_dir() / f"{name}.py"
    if not path.exists() or path.read_text() != source:
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(source)
        os.replace(tmp, path)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    _loaded[key] = module
    return module


def load_operators(kernel):
    """The core MPS operators (:mod:`mpsframe.operators.mps`) specialised for ``kernel``."""
    return load_loops(_CORE_TEMPLATE, kernel)
