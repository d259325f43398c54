"""Lazy re-exports for the package ``__init__`` files: a public name imports its module on
first use (so that importing a package costs nothing it does not use)."""

from __future__ import annotations

import importlib
from collections.abc import Callable


def lazy_exports(package: str, modules: dict[str, tuple[str, ...]], namespace: dict,
                 public: list[str]) -> tuple[dict[str, str], Callable, Callable]:
    """(name -> module, the package's ``__getattr__``, its ``__dir__``) for ``modules``
    (relative module -> names it exports); ``namespace``: the package's globals (a resolved
    name is stored there, so the next lookup is an ordinary one); ``public``: ``__all__``."""
    exports = {name: module for module, names in modules.items() for name in names}

    def __getattr__(name: str):
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module, package), name)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(public))

    return exports, __getattr__, __dir__
