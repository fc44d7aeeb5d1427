"""``get_params`` / ``set_params`` for the estimators of ``learning/`` (scikit-learn's contract).

:class:`ParamsMixin` is modelled on ``sklearn.base.BaseEstimator`` without importing scikit-learn
(the inference path must not load it): the hyperparameters are the arguments of the class's
``__init__`` (which stores each one as given, under its own name, and does nothing else),
read from its signature. ``get_params(deep=True)`` also gives a nested estimator's parameters as
``name__param``; ``set_params`` takes the same keys and returns the estimator. The names come
in signature order (scikit-learn sorts them), so JSON written from them keeps its key order.
"""

from __future__ import annotations

import inspect
from typing import Any

from graspchain.errors import InputError


class ParamsMixin:
    """``get_params`` / ``set_params`` from the ``__init__`` signature (see the module docstring)."""

    @classmethod
    def _param_names(cls) -> list[str]:
        if cls.__init__ is object.__init__:
            return []
        params = list(inspect.signature(cls.__init__).parameters.values())[1:]
        for p in params:
            if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
                raise TypeError(f"{cls.__name__}.__init__ must name its hyperparameters (no *args/**kwargs)")
        return [p.name for p in params]

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        """The hyperparameters ``{name: value}``; with ``deep``, also ``name__param`` of nested
        estimators."""
        out: dict[str, Any] = {}
        for name in self._param_names():
            value = getattr(self, name)
            if deep and hasattr(value, "get_params") and not isinstance(value, type):
                out.update((f"{name}__{k}", v) for k, v in value.get_params(deep=True).items())
            out[name] = value
        return out

    def set_params(self, **params) -> "ParamsMixin":
        """Set hyperparameters (``name`` or ``name__param`` of a nested estimator); returns ``self``."""
        names = self._param_names()
        nested: dict[str, dict[str, Any]] = {}
        for key, value in params.items():
            name, _, sub = key.partition("__")
            if name not in names:
                raise InputError(f"{type(self).__name__}.set_params: expected one of {names}, got {key!r}")
            if sub:
                nested.setdefault(name, {})[sub] = value
            else:
                setattr(self, name, value)
        for name, sub_params in nested.items():
            inner = getattr(self, name)
            if not hasattr(inner, "set_params"):
                raise InputError(f"{type(self).__name__}.set_params: {name!r} is {inner!r}, not an estimator "
                                 f"with parameters {sorted(sub_params)}")
            inner.set_params(**sub_params)
        return self
