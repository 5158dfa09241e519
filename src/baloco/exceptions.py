"""Exceptions raised by baloco, all under :class:`BalocoError`."""

from __future__ import annotations


class BalocoError(Exception):
    """Base class of every error baloco raises on purpose."""


class FileFormatError(BalocoError):
    """A file or mapping does not follow one of baloco's formats.

    Attributes:
        source: File (or other origin) of the data.
        key: Offending key path, e.g. ``contacts[1].phases[0].end``; empty for the whole file.
        expected: What the format expects at that key.
    """

    def __init__(self, source: str, key: str, expected: str) -> None:
        self.source = source
        self.key = key
        self.expected = expected
        where = f"{source}: {key}" if key else source
        super().__init__(f"{where}: {expected}")


class ScenarioError(FileFormatError):
    """A scenario does not follow the scenario format, or lacks what a method needs."""


class TrajectoryFormatError(FileFormatError):
    """A trajectory file does not follow the trajectory format."""


class TrajectoryMismatchError(TrajectoryFormatError):
    """A trajectory contradicts the scenario it is checked against in a way no plan of it could (another
    time grid, mass, gravity or contacts): it is not a plan of that scenario."""


class OptionError(BalocoError):
    """A solver or command option has an invalid value."""

    def __init__(self, option: str, expected: str) -> None:
        self.option = option
        self.expected = expected
        super().__init__(f"option {option!r}: {expected}")


class UnsupportedError(BalocoError):
    """A method cannot plan a scenario that uses a feature it does not support.

    Attributes:
        method: The baloco method.
        feature: The scenario's feature, e.g. ``contact regions``.
        reason: Why the method cannot honour it, and what to do instead.
    """

    def __init__(self, method: str, feature: str, reason: str) -> None:
        self.method = method
        self.feature = feature
        self.reason = reason
        super().__init__(f"{method} does not support {feature}: {reason}")


class SolverError(BalocoError):
    """A numerical solver failed in a way baloco could not recover from.

    Attributes:
        method: The baloco method that called the solver.
        reason: What went wrong, in the solver's words where available.
    """

    def __init__(self, method: str, reason: str) -> None:
        self.method = method
        self.reason = reason
        super().__init__(f"{method}: {reason}")


class OutputError(BalocoError):
    """A file or folder could not be written; what was there before is kept.

    Attributes:
        path: The file or folder.
        reason: Why, in the system's words where available.
        kept: What was kept, e.g. ``the previous file, if any, is unchanged``; empty when nothing was written.
    """

    def __init__(self, path: str, reason: str, kept: str = "") -> None:
        self.path = path
        self.reason = reason
        self.kept = kept
        super().__init__(f"cannot write {path!r}: {reason}" + (f"; {kept}" if kept else ""))
