"""Lazy re-exports for package ``__init__`` files (PEP 562).

A package that re-exports the public names of its modules imports them only when one of
those names is first used, so ``hri --help`` does not pay for networkx, shapely or numpy.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Sequence
from typing import Any

__all__ = ["lazy_exports"]


def lazy_exports(
    package: str, modules: Sequence[str], namespace: dict[str, Any]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """Return the module ``__getattr__`` and ``__dir__`` of a package with lazy re-exports.

    Parameters
    ----------
    package : str
        The package's name (for the error message).
    modules : sequence of str
        Full names of the modules whose ``__all__`` the package re-exports.
    namespace : dict
        The package's ``globals()``; resolved names are stored there, so each is looked up
        once.

    Returns
    -------
    (getattr, dir)
        To assign to the package's ``__getattr__`` and ``__dir__``. ``__all__`` is the
        concatenation of the modules' ``__all__``, computed on first use.
    """

    def load() -> list[str]:
        names: list[str] = list(namespace.get("_EAGER", ()))
        for mod_name in modules:
            mod = importlib.import_module(mod_name)
            for name in mod.__all__:
                namespace.setdefault(name, getattr(mod, name))
                names.append(name)
        namespace["__all__"] = names
        return names

    def getattr_(name: str) -> Any:
        if name == "__all__":
            return load()
        if name.startswith("__"):
            raise AttributeError(name)
        if name not in namespace:
            load()
        try:
            return namespace[name]
        except KeyError:
            raise AttributeError(f"module {package!r} has no attribute {name!r}") from None

    def dir_() -> list[str]:
        return sorted(set(namespace) | set(load()))

    return getattr_, dir_
