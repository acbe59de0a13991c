"""Agents: controllers and policy loaders sharing ``reset(seed=None)`` / ``act(obs, info)``.

An agent *spec* (what ``--agent`` takes) is one of

* a registered name (:data:`AGENT_NAMES`): ``cascaded``, ``coni-mpc``, ``world-mpc``, or a
  shipped policy ``ppo`` / ``sac`` / ``td3`` (the checkpoint committed for the env's task);
* the path of a Stable-Baselines3 ``model.zip``;
* ``module:attr``: an object importable from ``PYTHONPATH`` (``attr`` may be dotted), a class
  or a factory. It is called with the env when it takes a positional argument (``cls(env,
  **options)``), else with the options only (``cls(**options)``); the object it returns must
  have ``reset(seed=None)`` and ``act(obs, info)``. An object that already has both methods is
  used as it is (no options).
"""

from __future__ import annotations

import importlib
import inspect
import re
from typing import Any

from agents.base import Agent, obs_field
from agents.cascaded import Cascaded, CascadedConfig
from agents.coni_mpc import ConiMPC

AGENT_NAMES = ("cascaded", "coni-mpc", "world-mpc", "ppo", "sac", "td3")
_SPEC = re.compile(r"^[A-Za-z_][\w]*(\.[A-Za-z_][\w]*)*:[A-Za-z_][\w]*(\.[A-Za-z_][\w]*)*$")


def is_import_spec(spec: Any) -> bool:
    """Whether ``spec`` has the form ``module:attr`` (``pkg.mod:Class``, ``mod:make.fn``)."""
    return isinstance(spec, str) and bool(_SPEC.match(spec))


def resolve_import_spec(spec: str) -> Any:
    """The object ``module:attr`` names; ``ImportError`` / ``AttributeError`` say what is
    missing (the module, or the attribute in it)."""
    if not is_import_spec(spec):
        raise ValueError(f"{spec!r} is not of the form module:attr")
    mod_name, attr = spec.split(":", 1)
    mod = importlib.import_module(mod_name)
    obj: Any = mod
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise AttributeError(f"module {mod_name!r} has no attribute {attr!r}")
        obj = getattr(obj, part)
    return obj


def _is_agent(obj: Any) -> bool:
    return callable(getattr(obj, "reset", None)) and callable(getattr(obj, "act", None))


def _takes_env(factory: Any) -> bool:
    """Whether ``factory`` takes a positional argument (the env) besides keyword options."""
    try:
        sig = inspect.signature(factory)
    except (TypeError, ValueError):  # a builtin without a signature: try with the env
        return True
    return any(p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD, p.VAR_POSITIONAL)
               for p in sig.parameters.values())


def build_import_spec(spec: str, env: Any, **options: Any) -> Any:
    """The agent ``module:attr`` makes for ``env`` (see the module docstring)."""
    obj = resolve_import_spec(spec)
    if not inspect.isclass(obj) and _is_agent(obj):
        if options:
            raise TypeError(f"{spec} is an agent object, not a class or factory: it takes no "
                            f"options, got {sorted(options)}")
        return obj
    if not callable(obj):
        raise TypeError(f"{spec} is neither a class or factory nor an object with reset() and "
                        f"act(); got {type(obj).__name__}")
    agent = obj(env, **options) if _takes_env(obj) else obj(**options)
    if not _is_agent(agent):
        raise TypeError(f"{spec} returned {type(agent).__name__}, which lacks reset(seed=None) "
                        "and act(obs, info)")
    return agent


def make_agent(name: str, env: Any, **overrides: Any) -> Any:
    """Build an agent for ``env`` from a spec (see the module docstring): a controller, a
    shipped policy (``ppo``, ``sac``, ``td3``), a path to any SB3 ``model.zip``, or
    ``module:attr``."""
    if name == "cascaded":
        return Cascaded.for_env(env, **overrides)
    if name == "coni-mpc":
        return ConiMPC.for_env(env, **overrides)
    if name == "world-mpc":
        from agents.world_mpc import WorldMPC

        return WorldMPC.for_env(env, **overrides)
    if name in ("ppo", "sac", "td3") or str(name).endswith(".zip"):
        from agents.sb3_policy import SB3Policy

        unknown = sorted(set(overrides) - {"idle_on_touchdown"})
        if unknown:
            raise ValueError(f"agent {name!r}: unknown option(s) {', '.join(unknown)}; an SB3 "
                             "policy takes only idle_on_touchdown (true/false)")
        if str(name).endswith(".zip"):
            return SB3Policy.load(name, env, **overrides)
        return SB3Policy.for_env(env, algo=name, **overrides)
    if is_import_spec(name):
        return build_import_spec(name, env, **overrides)
    raise ValueError(f"unknown agent {name!r}; valid: {', '.join(AGENT_NAMES)}, a path to an "
                     "SB3 model.zip, or module:attr")


__all__ = ["Agent", "Cascaded", "CascadedConfig", "ConiMPC", "make_agent", "obs_field",
           "AGENT_NAMES", "build_import_spec", "is_import_spec", "resolve_import_spec"]
