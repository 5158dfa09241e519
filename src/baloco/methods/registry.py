"""The method contract: each planning method registers its options, its transcription and its solver loop.

A :class:`Method` ties together

- ``options``: a frozen dataclass of keyword options, whose ``__post_init__``
  checks each value (naming the option and what it expects);
- ``build(scenario) -> problem``: the transcription of the scenario into the
  method's arrays, done once;
- ``run(problem, options) -> Trajectory``: the solver loop, judged by the
  independent balance check.

:func:`solve` is their composition, with the options checked once by
:func:`parse_options`. A new method registers itself with :func:`register`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from ..exceptions import OptionError
from ..model import Scenario
from ..trajectory import Trajectory

OptionsT = TypeVar("OptionsT")
ProblemT = TypeVar("ProblemT")


@dataclass(frozen=True)
class Method(Generic[OptionsT, ProblemT]):
    """A planning method.

    Attributes:
        name: Its name, as given to :func:`solve` and written to the trajectory file.
        options: Its options dataclass (keyword options of :func:`solve`).
        build: Transcription of a scenario into its problem.
        run: Its solver loop on a built problem.
        summary: One line on what it solves.
    """

    name: str
    options: type[OptionsT]
    build: Callable[[Scenario], ProblemT]
    run: Callable[[ProblemT, OptionsT], Trajectory]
    summary: str = ""

    def option_names(self) -> list[str]:
        """Its option names, sorted."""
        return sorted(f.name for f in dataclasses.fields(self.options))  # type: ignore[arg-type]

    def parse(self, options: Mapping[str, Any]) -> OptionsT:
        """``options`` as its options dataclass; see :func:`parse_options`."""
        return parse_options(self, options)

    def solve(self, scenario: Scenario, **options: Any) -> Trajectory:
        """Check ``options``, transcribe ``scenario`` and run the solver loop."""
        parsed = self.parse(options)
        return self.run(self.build(scenario), parsed)


METHODS: dict[str, Method[Any, Any]] = {}
"""The registered methods by name."""


def register(method: Method[Any, Any]) -> Method[Any, Any]:
    """Add ``method`` to :data:`METHODS` (under its name) and return it.

    Raises:
        ValueError: when another method has the same name.
    """
    known = METHODS.get(method.name)
    if known is not None and known is not method:
        raise ValueError(f"a method named {method.name!r} is already registered")
    METHODS[method.name] = method
    return method


def parse_options(method: Method[OptionsT, Any], options: Mapping[str, Any]) -> OptionsT:
    """The options of ``method`` from keyword ``options``, checked once.

    Raises:
        OptionError: for an unknown option (listing the valid ones, sorted) or
            a bad value (naming the option and what it expects).
    """
    valid = method.option_names()
    for name in options:
        if name not in valid:
            raise OptionError(name, f"unknown option of method {method.name}; expected one of {', '.join(valid)}")
    return method.options(**options)


def get(method: str) -> Method[Any, Any]:
    """The registered method called ``method``.

    Raises:
        OptionError: when there is none.
    """
    if method not in METHODS:
        raise OptionError("method", f"expected one of {', '.join(sorted(METHODS))}, got {method!r}")
    return METHODS[method]


def solve(scenario: Scenario, method: str = "aqp", **options: Any) -> Trajectory:
    """Plan a CoM trajectory for ``scenario`` with ``method`` (see :data:`METHODS`).

    The returned trajectory's status is decided by :func:`baloco.check_balance`;
    a solve whose solver fails still returns its last iterate, with
    ``termination`` ``solver_failed`` and the reason in ``message``.

    Raises:
        OptionError: for an unknown method or option, or a bad option value.
        ScenarioError: when the scenario lacks what the method needs.
    """
    return get(method).solve(scenario, **options)


def check_count(name: str, value: object, optional: bool = False) -> None:
    """Raise OptionError unless ``value`` is a positive integer (or ``None`` when ``optional``)."""
    if optional and value is None:
        return
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise OptionError(name, f"expected a positive integer, got {value!r}")


def check_margin(name: str, value: object) -> None:
    """Raise OptionError unless ``value`` is a relative tightening in [0, 1)."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not 0 <= value < 1:
        raise OptionError(name, f"expected a number in [0, 1), got {value!r}")
