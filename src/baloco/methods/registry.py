"""The method contract: each planning method registers what it is, how it plans, and what its users may ask of it.

A :class:`Method` ties together

- ``options``: a frozen dataclass of keyword options, whose ``__post_init__``
  checks each value (naming the option and what it expects);
- ``build(scenario, limits) -> problem``: the transcription of the scenario (and
  of optional linear CoM limits) into the method's arrays, done once;
- ``run(problem, options, warm_start) -> Trajectory``: the solver loop, which
  builds the trajectory and leaves its verdict to :func:`baloco.methods.solve`;

and what the CLI and the receding-horizon controller ask about it: its
:class:`Formulation`, whether it chooses contact positions in regions and
honours force limits, how it starts from a previous window's plan
(``warm_start``) and which options it takes in a controller's window
(``window_options``). A new method registers itself with :func:`register`.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from enum import Enum
from typing import Any, Generic, TypeVar

from ..exceptions import OptionError
from ..model import ComLimits, Scenario
from ..trajectory import Trajectory
from .quartic import load_kernels as load_quartic
from .warm import COLD, WarmStart

OptionsT = TypeVar("OptionsT")
ProblemT = TypeVar("ProblemT")

DEFAULT_METHOD = "aqp"
"""The method of :func:`baloco.solve`, the CLI and the controller when none is named."""


class Formulation(Enum):
    """What a method's plan decides between samples.

    ``ACCELERATION``: finite differences, each acceleration held over its interval. ``JERK``: a
    piecewise-constant jerk, so the acceleration is continuous: a receding-horizon window may then
    leave its initial acceleration to the plan (free start) and make a new contact one period late, the
    touch-down sample being balanced without it as the robot is just before (docs/mpc.md).
    """

    ACCELERATION = "acceleration"
    JERK = "jerk"

    @property
    def continuous_acceleration(self) -> bool:
        """Whether the plan's acceleration is continuous across samples."""
        return self is Formulation.JERK


@dataclass(frozen=True)
class WindowRequest:
    """What a receding-horizon controller asks of one window's plan, in the methods' terms.

    Attributes:
        min_height: Least height of the CoM above the supports [m] (the legs' shortest length), 0 for none.
        foothold_weight: Weight of a cost towards the preferred region positions [N^2/m^2] (the warm start's
            ``preferred_positions``), 0 when the window has no region phase.
        tolerance: Largest balance residual at which the window's plan is good enough [N] (a window is planned
            again one period later, so it stops well inside the contract's tolerance rather than at the
            method's default), 0 for the method's own default.
        budget: Most subproblems the window may take, 0 for the method's own cap; a window that has not met
            ``tolerance`` by then hands on its last iterate with the reason.
        objective_tolerance: Relative change of the objective between subproblems at which the window's plan
            has settled (a window is planned again one period later, starting from this plan), 0 for the
            method's own default.
    """

    min_height: float = 0.0
    foothold_weight: float = 0.0
    tolerance: float = 0.0
    budget: int = 0
    objective_tolerance: float = 0.0


def cold(_previous: Trajectory) -> WarmStart:
    """No warm start from a previous plan."""
    return COLD


def no_kernels() -> None:
    """No compiled kernels of its own."""


def no_window_options(_request: WindowRequest) -> dict[str, Any]:
    """No window options: the method plans a controller's window as any scenario."""
    return {}


@dataclass(frozen=True)
class Method(Generic[OptionsT, ProblemT]):
    """A planning method.

    Attributes:
        name: Its name, as given to :func:`baloco.solve` and written to the trajectory file.
        options: Its options dataclass (keyword options of :func:`baloco.solve`).
        build: Transcription of a scenario and optional linear CoM limits (hard constraints) into its problem.
        run: Its solver loop on a built problem, from a warm start (:data:`~.warm.COLD` for none).
        summary: One line on what it solves.
        formulation: What its plan decides between samples (the controller's command and window follow it).
        regions: Whether it chooses the positions of region phases; without, its ``build`` refuses a scenario
            with regions (:class:`~baloco.exceptions.UnsupportedError`) and a controller plans such windows
            with the latest positions only.
        force_limits: Whether it honours contact force limits and grasps; :func:`baloco.solve` refuses a
            scenario with them otherwise.
        warm_start: Its start from a previous control window's plan, shifted by one period.
        window_options: The options it takes to honour a controller's :class:`WindowRequest`.
        kernels: Loads (or compiles) its compiled kernels; :func:`prepare` calls it once per process.
    """

    name: str
    options: type[OptionsT]
    build: Callable[[Scenario, ComLimits | None], ProblemT]
    run: Callable[[ProblemT, OptionsT, WarmStart], Trajectory]
    summary: str = ""
    formulation: Formulation = Formulation.ACCELERATION
    regions: bool = False
    force_limits: bool = False
    warm_start: Callable[[Trajectory], WarmStart] = cold
    window_options: Callable[[WindowRequest], Mapping[str, Any]] = no_window_options
    kernels: Callable[[], None] = no_kernels

    def option_names(self) -> list[str]:
        """Its option names, sorted."""
        return sorted(f.name for f in dataclasses.fields(self.options))  # type: ignore[arg-type]

    def parse(self, options: Mapping[str, Any]) -> OptionsT:
        """``options`` as its options dataclass; see :func:`parse_options`."""
        return parse_options(self, options)

    def plan(
        self, scenario: Scenario, limits: ComLimits | None = None, warm_start: WarmStart = COLD, **options: Any
    ) -> Trajectory:
        """Check ``options``, transcribe ``scenario`` and run the solver loop: the trajectory as the method
        builds it, not judged (:func:`baloco.methods.solve` judges it)."""
        parsed = self.parse(options)
        return self.run(self.build(scenario, limits), parsed, warm_start)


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


def unregister(name: str) -> None:
    """Remove the method called ``name`` from :data:`METHODS` (nothing when there is none)."""
    METHODS.pop(name, None)
    _PREPARED.discard(name)


@contextmanager
def registered(method: Method[Any, Any]) -> Iterator[Method[Any, Any]]:
    """``method`` registered for the ``with`` block, unregistered after it (e.g. a test's method)."""
    register(method)
    try:
        yield method
    finally:
        unregister(method.name)


def parse_options(method: Method[OptionsT, Any], options: Mapping[str, Any]) -> OptionsT:
    """The options of ``method`` from keyword ``options``, checked once.

    Raises:
        OptionError: for an unknown option (listing the valid ones, sorted) or
            a bad value (naming the option and what it expects).
    """
    valid = method.option_names() if options else []
    for name in options:
        if name not in valid:
            raise OptionError(name, f"unknown option of method {method.name}; expected one of {', '.join(valid)}")
    return method.options(**options)


_PREPARED: set[str] = set()


def prepare(method: str) -> float:
    """Load the compiled kernels of ``method`` and of the independent check (from numba's disk cache, or compile
    them), once per process: the seconds it took, 0 when done before.

    :func:`baloco.methods.solve` calls it before the method's clock starts and a controller before its first
    period, so that neither a ``solve_seconds`` nor a period's time includes loading or compiling.

    Raises:
        OptionError: when no method is called ``method``.
    """
    chosen = get(method)
    if method in _PREPARED:
        return 0.0
    from ..balance.lawson import load_kernels  # here: numba is imported only when a method first runs

    start = time.perf_counter()
    load_kernels()
    load_quartic()
    chosen.kernels()
    _PREPARED.add(method)
    return time.perf_counter() - start


def get(method: str) -> Method[Any, Any]:
    """The registered method called ``method``.

    Raises:
        OptionError: when there is none.
    """
    if method not in METHODS:
        raise OptionError("method", f"expected one of {', '.join(sorted(METHODS))}, got {method!r}")
    return METHODS[method]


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
