"""The package's version, importable from every layer (``airsusp.__version__``)."""

__all__ = ["__version__"]

__version__ = "0.1.0"
