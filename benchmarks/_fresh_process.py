"""Run one benchmark case in a fresh Python process and read back its JSON line.

Each case of the benchmark scripts runs in its own process, so that it gets its own
numba thread count, its own peak-memory reading and no state from the case before.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path


def run_case_script(code, overrides, config, threads, cache=None, env_extra=None):
    """Run ``code`` as ``python -c code OVERRIDES_JSON CONFIG OUT.nc`` (OUT.nc in a temporary
    directory) with ``NUMBA_NUM_THREADS=threads``; ``cache`` sets numba's and mpsframe's cache
    directories. Returns the dict printed as the last stdout line, or ``{"error": last stderr line}``."""
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads), **(env_extra or {}))
    if cache is not None:
        env.update(NUMBA_CACHE_DIR=str(cache), MPSFRAME_CACHE_DIR=str(cache))
    with tempfile.TemporaryDirectory() as tmp:
        proc = subprocess.run([sys.executable, "-c", code, json.dumps(overrides), str(config), str(Path(tmp) / "case.nc")],
                              env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        tail = proc.stderr.strip().splitlines()
        return {"error": tail[-1] if tail else f"exit {proc.returncode}"}
    return json.loads(proc.stdout.strip().splitlines()[-1])
