"""The version of mpsframe (kept apart so that any layer can read it without importing the package's lazy API)."""

__version__ = "0.1.0"
