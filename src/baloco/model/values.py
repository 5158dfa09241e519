"""Value rules of the scenario format: the documented bounds, and numbers and vectors read from
anything array-like, with a :class:`~baloco.exceptions.ScenarioError` naming the key on failure.

The model types (:class:`~baloco.model.Scenario` and its parts) call these on construction, so a
scenario built in Python obeys exactly the rules of a scenario file. docs/formats.md lists the
bounds; they keep every number far from overflow and underflow downstream.
"""

from __future__ import annotations

import math
import reprlib
import unicodedata
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..exceptions import ScenarioError

IN_MEMORY = "<memory>"  # source of errors raised by objects built in Python
DEFAULT_GRAVITY = (0.0, 0.0, -9.81)  # [m/s^2] robot.gravity when a file does not give it


@dataclass(frozen=True)
class Bound:
    """The interval a number must lie in, with its unit and the rule a user should read first.

    Attributes:
        low: Smallest allowed value.
        high: Largest allowed value.
        unit: SI unit, e.g. ``kg``; empty for none.
        rule: The physical rule, e.g. ``> 0``, shown before the numeric range.
        open_low: Whether ``low`` itself is excluded.
    """

    low: float
    high: float
    unit: str = ""
    rule: str = ""
    open_low: bool = False

    def holds(self, value: float) -> bool:
        """Whether the finite ``value`` lies in the interval."""
        above = value > self.low if self.open_low else value >= self.low
        return above and value <= self.high

    def describe(self) -> str:
        """``a number > 0 in (0, 10] s``."""
        left = "(" if self.open_low else "["
        unit = f" {self.unit}" if self.unit else ""
        rule = f"{self.rule} " if self.rule else ""
        return f"a number {rule}in {left}{self.low:g}, {self.high:g}]{unit}"


COORDINATE = 1e4  # [m] largest |coordinate| of any position, offset or region vertex
COORDINATES = Bound(-COORDINATE, COORDINATE, "m")
LENGTHS = Bound(0.0, COORDINATE, "m", "> 0", open_low=True)  # rectangle sides, reach
MASS = Bound(1e-6, 1e6, "kg", "> 0")
GRAVITY = Bound(-1e3, 1e3, "m/s^2")
MIN_GRAVITY = 1e-3  # [m/s^2] smallest |g|: without gravity nothing can be balanced
VELOCITY = Bound(-1e2, 1e2, "m/s")
ACCELERATION = Bound(-1e3, 1e3, "m/s^2")
MAX_ACCELERATION = Bound(0.0, 1e3, "m/s^2", "> 0", open_low=True)
DT = Bound(0.0, 10.0, "s", "> 0", open_low=True)
MIN_DT = 1e-6  # [s]
DURATION = Bound(0.0, 1e6, "s", "> 0", open_low=True)
TIME = Bound(-1e6, 1e6, "s")  # phase start and end, waypoint times
YAW = Bound(-1e3, 1e3, "rad")
FRICTION = Bound(0.0, 1e6, "", "> 0", open_low=True)
FORCE = Bound(0.0, 1e7, "N", "> 0", open_low=True)  # max_force of a contact
NORMAL = Bound(-1e4, 1e4)
WEIGHT = Bound(0.0, 1e10, "", ">= 0")
SLACK = Bound(0.0, 1e10, "", "> 0", open_low=True)
MAX_INTERVALS = 100_000  # largest K = duration / dt
MIN_NORMAL = 1e-12  # shortest normal vector that is normalised rather than called zero

_SHOW = reprlib.Repr()
_SHOW.maxlevel, _SHOW.maxstring, _SHOW.maxother, _SHOW.maxlist, _SHOW.maxdict = 2, 40, 40, 4, 4


def shown(value: Any) -> str:
    """A short, always computable description of ``value`` for an error message."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 128:
        return f"an integer of {math.floor(value.bit_length() * math.log10(2)) + 1} digits"
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape} ({value.dtype})"
    try:
        text = _SHOW.repr(value)
    except Exception:  # a user object whose repr fails must not hide the real error
        text = f"<{type(value).__name__}>"
    kind = "nothing" if value is None else type(value).__name__
    return f"{text} ({kind})"


def join_key(prefix: str, key: str) -> str:
    """``contacts[1]`` + ``phases[0].end`` -> ``contacts[1].phases[0].end``."""
    if not prefix:
        return key
    if not key:
        return prefix
    return f"{prefix}{key}" if key.startswith("[") else f"{prefix}.{key}"


def within(error: ScenarioError, source: str, prefix: str) -> ScenarioError:
    """``error`` (raised by a part built on its own) as seen from ``source`` at ``prefix``."""
    return ScenarioError(source, join_key(prefix, error.key), error.expected)


def is_number(value: Any) -> bool:
    """Whether ``value`` is a real number (a bool is not)."""
    return isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool | np.bool_)


def number(value: Any, key: str, bound: Bound, source: str = IN_MEMORY) -> float:
    """``value`` as a float inside ``bound``.

    Raises:
        ScenarioError: at ``key`` when it is not a finite number inside ``bound``.
    """
    if not is_number(value):
        raise ScenarioError(source, key, f"expected {bound.describe()}, got {shown(value)}")
    try:
        result = float(value)
    except OverflowError:
        raise ScenarioError(source, key, f"expected {bound.describe()}, got {shown(value)}") from None
    if not math.isfinite(result):
        raise ScenarioError(source, key, f"expected a finite number ({bound.describe()}), got {result}")
    if not bound.holds(result):
        raise ScenarioError(source, key, f"expected {bound.describe()}, got {result:g}")
    return result


def optional_number(value: Any, key: str, bound: Bound, source: str = IN_MEMORY) -> float | None:
    """:func:`number`, or ``None`` for ``None``."""
    return None if value is None else number(value, key, bound, source)


def all_inside(array: NDArray[np.float64], bound: Bound) -> bool:
    """Whether every number of ``array`` is finite and inside ``bound`` (what :func:`number` accepts)."""
    inside = array > bound.low if bound.open_low else array >= bound.low
    return bool(np.all(inside & (array <= bound.high) & np.isfinite(array)))


def _is_sequence(value: Any) -> bool:
    if isinstance(value, np.ndarray):
        return value.ndim > 0
    return isinstance(value, list | tuple)


def numbers(
    value: Any, key: str, bound: Bound, length: int | None, what: str, source: str = IN_MEMORY
) -> NDArray[np.float64]:
    """``value`` (a list, tuple or array) as a float array of ``length`` numbers inside ``bound``.

    Raises:
        ScenarioError: at ``key`` for a wrong length, at ``key[i]`` for a bad element.
    """
    if isinstance(value, np.ndarray) and value.dtype.kind == "f" and value.ndim == 1:
        array = np.array(value, dtype=np.float64)
        if (length is None or len(array) == length) and all_inside(array, bound):
            return array
    if not _is_sequence(value):
        raise ScenarioError(source, key, f"expected {what}, got {shown(value)}")
    items = list(value)
    if length is not None and len(items) != length:
        raise ScenarioError(source, key, f"expected {what}, got {len(items)} item(s)")
    return np.array([number(item, f"{key}[{i}]", bound, source) for i, item in enumerate(items)], dtype=np.float64)


def vector(value: Any, key: str, bound: Bound = COORDINATES, source: str = IN_MEMORY) -> NDArray[np.float64]:
    """``value`` as a 3-vector of finite numbers inside ``bound``."""
    return numbers(value, key, bound, 3, "a list of 3 finite numbers", source)


def optional_vector(
    value: Any, key: str, bound: Bound = COORDINATES, source: str = IN_MEMORY
) -> NDArray[np.float64] | None:
    """:func:`vector`, or ``None`` for ``None``."""
    return None if value is None else vector(value, key, bound, source)


def vectors(
    value: Any, key: str, what: str, bound: Bound = COORDINATES, source: str = IN_MEMORY
) -> NDArray[np.float64]:
    """``value`` as an ``(n, 3)`` array with n >= 1, row ``i`` checked at ``key[i]``."""
    if isinstance(value, np.ndarray) and value.ndim == 2 and value.shape[1] == 3 and len(value) > 0:
        rows = [vector(row, f"{key}[{i}]", bound, source) for i, row in enumerate(value)]
        return np.array(rows, dtype=np.float64).reshape(-1, 3)
    if not _is_sequence(value) or len(value) == 0:
        raise ScenarioError(source, key, f"expected {what}, got {shown(value)}")
    return np.array([vector(row, f"{key}[{i}]", bound, source) for i, row in enumerate(value)], dtype=np.float64)


def unit_normal(value: Any, key: str, source: str = IN_MEMORY) -> NDArray[np.float64]:
    """``value`` as a unit vector (a non-unit normal is normalised)."""
    normal = vector(value, key, NORMAL, source)
    norm = float(np.linalg.norm(normal))
    if norm < MIN_NORMAL:
        raise ScenarioError(source, key, "expected a non-zero normal vector")
    if abs(norm - 1.0) <= 4 * np.finfo(float).eps:
        return normal  # already unit: normalising again could change its last bits (a saved file must load back equal)
    return normal / norm


def text(value: Any, key: str, non_empty: bool, source: str = IN_MEMORY, printable: bool = False) -> str:
    """``value`` as a string (non-empty when asked; with ``printable``, a name: no control, format or
    separator character, such as NUL, a newline or a right-to-left override)."""
    if not isinstance(value, str) or (non_empty and not value):
        raise ScenarioError(source, key, f"expected a {'non-empty ' if non_empty else ''}string, got {shown(value)}")
    if printable:
        for index, char in enumerate(value):
            if unicodedata.category(char)[0] == "C" or unicodedata.category(char) in ("Zl", "Zp"):
                raise ScenarioError(
                    source,
                    key,
                    f"expected a name of printable characters, got {shown(value)}: U+{ord(char):04X} "
                    f"({unicodedata.name(char, unicodedata.category(char))}) at index {index} is not printable",
                )
    return value
