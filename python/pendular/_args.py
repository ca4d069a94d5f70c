"""Reading the API's physical arguments: a number in SI units or a string with its unit,
through the configs' own parser (``pendular.config.parse_quantity``), with errors naming
the argument; and the deprecated spellings kept for one release.

Angles given as bare numbers are radians everywhere; degrees come through a unit string
(``"10 deg"``) or a ``_deg`` name.
"""

from __future__ import annotations

import functools
import math
import re
import warnings
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np
import numpy.typing as npt

from .config import parse_quantity

#: A physical scalar: a number in SI units or a string with a unit (``"4 kPa"``).
Quantity = float | int | str

F = TypeVar("F", bound=Callable[..., Any])


def quantity(name: str, value: object, dimension: str) -> float:
    """``value`` in SI units; ValueError naming ``name`` for a bad number or unit."""
    if isinstance(value, np.generic):
        value = value.item()
    try:
        return parse_quantity(value, dimension)
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None


def optional(name: str, value: object, dimension: str) -> float | None:
    """``quantity``, or None (the engine's default) for None."""
    return None if value is None else quantity(name, value, dimension)


_DEGREES = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(?:deg|°)\s*$")


def angle_deg(name: str, value: object) -> float | None:
    """An angle argument in degrees, for the engine's ``_deg`` parameters: a string in
    degrees is read exactly (no trip through radians, which can move the last bit), a
    bare number is radians; None stays None (the engine's default)."""
    if value is None:
        return None
    if isinstance(value, str) and (m := _DEGREES.match(value)):
        return float(m.group(1))
    return math.degrees(quantity(name, value, "angle"))


def friction_degrees(name: str, value: object) -> float | None:
    """A friction angle argument (rad, or a string in degrees) in degrees for the engine,
    checked to be in [0, pi/2) here so that the error names ``name``."""
    deg = angle_deg(name, value)
    if deg is not None and not (0.0 <= deg < 90.0):
        raise ValueError(
            f"{name}: is {math.radians(deg):.6g} rad ({deg:.6g} deg); valid range [0, pi/2) "
            '(a bare number is radians: write "20 deg" for degrees)'
        )
    return deg


def quantities(name: str, value: object, dimension: str) -> npt.NDArray[np.float64]:
    """An array argument in SI units: numbers (any shape) as they are, or one string
    with a unit; ValueError naming ``name`` otherwise."""
    if isinstance(value, str):
        return np.asarray(quantity(name, value, dimension), dtype=np.float64)
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"{name}: must be a real number, an array of them or a string with a unit, "
            f"got {value!r}"
        ) from exc


def warn_renamed(old: str, new: str, stacklevel: int = 3) -> None:
    warnings.warn(
        f"{old} is deprecated and goes in the next release: use {new}",
        DeprecationWarning,
        stacklevel=stacklevel,
    )


def renamed(old: str, new: str, degrees: bool = False) -> Callable[[F], F]:
    """Accept the keyword ``old`` for ``new`` for one release, with a DeprecationWarning;
    ``degrees``: the old keyword was in degrees (passed on as ``"<x> deg"``)."""

    def deco(f: F) -> F:
        @functools.wraps(f)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            if old in kwargs:
                if kwargs.get(new) is not None:
                    raise TypeError(f"give {new} or {old} (deprecated), not both")
                v = kwargs.pop(old)
                warn_renamed(f"the keyword {old}", new)
                kwargs[new] = None if v is None else (f"{float(v)!r} deg" if degrees else v)
            return f(*args, **kwargs)

        return wrapper  # type: ignore[return-value]

    return deco


def keyword_only(positional: int, names: tuple[str, ...]) -> Callable[[F], F]:
    """The arguments ``names``, keyword-only now, still accepted in position after the
    ``positional`` geometric ones for one release, with a DeprecationWarning."""

    def deco(f: F) -> F:
        @functools.wraps(f)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            if len(args) > positional:
                extra = args[positional:]
                if len(extra) > len(names):
                    raise TypeError(
                        f"{f.__name__}() takes {positional} positional arguments "
                        f"and the keywords {', '.join(names)}"
                    )
                given = names[: len(extra)]
                warnings.warn(
                    f"{f.__name__}(): passing {', '.join(given)} by position is deprecated "
                    "and goes in the next release: pass them by keyword",
                    DeprecationWarning,
                    stacklevel=2,
                )
                for k, v in zip(given, extra, strict=True):
                    if k in kwargs:
                        raise TypeError(f"{f.__name__}() got {k} twice")
                    kwargs[k] = v
                args = args[:positional]
            return f(*args, **kwargs)

        return wrapper  # type: ignore[return-value]

    return deco


def cli_type(dimension: str) -> Callable[[str], float]:
    """An argparse ``type``: a number in SI units or a string with a unit."""
    import argparse

    def parse(text: str) -> float:
        try:
            return parse_quantity(float(text) if _is_number(text) else text, dimension)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = dimension.replace("_", " ")
    return parse


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def cli_angle(args: Any, name: str = "contact_angle") -> float | None:
    """The contact angle [rad] of a command: ``--contact-angle`` (rad or a unit string) or
    ``--theta-deg`` (degrees); None (the engine's default) when neither is given."""
    a, deg = getattr(args, name), getattr(args, "theta_deg", None)
    if a is not None and deg is not None:
        raise SystemExit("give --contact-angle or --theta-deg, not both")
    return math.radians(deg) if deg is not None else a
