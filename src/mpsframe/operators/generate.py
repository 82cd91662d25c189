"""Specialise the operator template for one kernel and import it (cached on disk)."""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import sys
from pathlib import Path

import mpsframe

_TEMPLATE = Path(__file__).with_name("mps.py")
_MARK = "from mpsframe.kernels.builtin import spiky as weight  # KERNEL-IMPORT"
_FASTMATH_MARK = 'FASTMATH = {"reassoc", "nsz", "arcp", "contract"}  # FASTMATH-FLAGS'
_loaded: dict = {}


def cache_dir() -> Path:
    """Directory of generated operator modules (``MPSFRAME_CACHE_DIR`` or ~/.cache/mpsframe)."""
    root = os.environ.get("MPSFRAME_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "mpsframe"
    )
    path = Path(root) / "generated"
    path.mkdir(parents=True, exist_ok=True)
    return path


def load_operators(kernel):
    """Return the operator module specialised for ``kernel`` (a :class:`Kernel`).

    The module name carries a hash of the generated source, the package version and
    the kernel's source, so a changed kernel gets fresh compiled code. With the
    environment variable ``MPSFRAME_FASTMATH=0`` the parallel neighbour loops are
    generated without fast-math flags (strict IEEE; slower, see ``FASTMATH`` in mps.py).
    """
    module_name, func_name = kernel.import_path
    strict = os.environ.get("MPSFRAME_FASTMATH", "1").strip().lower() in ("0", "false", "no", "off")
    key = (module_name, func_name, strict)
    if key in _loaded:
        return _loaded[key]
    template = _TEMPLATE.read_text()
    if _MARK not in template or _FASTMATH_MARK not in template:  # pragma: no cover - guards template edits
        raise RuntimeError("operator template lost its kernel import or fast-math marker")
    if strict:
        template = template.replace(_FASTMATH_MARK, "FASTMATH = False  # FASTMATH-FLAGS (MPSFRAME_FASTMATH=0)")
    py = getattr(kernel.weight, "py_func", kernel.weight)
    try:
        ksrc = inspect.getsource(py)
    except (OSError, TypeError):
        ksrc = repr(py)
    digest = hashlib.sha1((template + mpsframe.__version__ + module_name + func_name + ksrc).encode()).hexdigest()[:12]
    safe = "".join(ch if ch.isalnum() else "_" for ch in f"{module_name}_{func_name}")
    name = f"mpsframe_ops_{safe}_{digest}"
    path = cache_dir() / f"{name}.py"
    source = template.replace(_MARK, f"from {module_name} import {func_name} as weight  # KERNEL-IMPORT")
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
