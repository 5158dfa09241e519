"""Both methods estimate their peak memory before allocating anything and refuse, with the estimate, a solve
that does not fit the budget (model.sizes.check_memory); the estimate is the documented model."""

from __future__ import annotations

import pytest

from baloco.exceptions import OptionError, ScenarioError
from baloco.methods import solve
from baloco.methods.aqp.problem import MEMORY as AQP_MEMORY
from baloco.methods.fppsca.problem import MEMORY as FPPSCA_MEMORY
from baloco.model import builtin_text, parse_scenario_text, sizes
from baloco.model.sizes import MEMORY_VARIABLE, MemoryModel, parse_bytes


def walk_at(dt: float) -> str:
    """The walk (4.5 s, 8 contact points) sampled every ``dt``."""
    return builtin_text("walk").replace("dt: 0.1", f"dt: {dt}", 1)


@pytest.mark.parametrize(("method", "model"), [("aqp", AQP_MEMORY), ("fppsca", FPPSCA_MEMORY)])
def test_a_solve_over_the_budget_is_refused_with_its_estimate(
    method: str, model: MemoryModel, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The walk at K = 45,000 (dt = 1e-4) on a machine whose 80 % is just below the estimate (fixed + (K + 1)
    (per sample + 8 per point)) is refused at timing.dt, the message giving the method, K, the estimate and the
    budget, at once: nothing of the size of the problem is allocated."""
    need = model.fixed + 45_001 * (model.per_sample + 8 * model.per_point)
    machine = int(need / 0.8 * 0.99)
    monkeypatch.delenv(MEMORY_VARIABLE, raising=False)
    monkeypatch.setattr(sizes, "machine_bytes", lambda: machine)
    scenario = parse_scenario_text(walk_at(1e-4), source="walk-fine.yaml")
    with pytest.raises(ScenarioError) as caught:
        solve(scenario, method=method)
    error = caught.value
    assert error.source == "walk-fine.yaml" and error.key == "timing.dt"
    assert method in error.expected and "K = 45,000" in error.expected
    assert f"would need about {sizes.shown_bytes(need)}" in error.expected
    assert f"budget of {sizes.shown_bytes(0.8 * machine)} (80% of the memory available" in error.expected


@pytest.mark.parametrize("method", ["aqp", "fppsca"])
def test_the_budget_variable_sets_the_limit(method: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """$BALOCO_MEMORY_LIMIT=1M refuses even the built-in walk (K = 45), naming the variable as the budget."""
    monkeypatch.setenv(MEMORY_VARIABLE, "1M")
    with pytest.raises(ScenarioError, match=r"budget of 1 MiB \(\$BALOCO_MEMORY_LIMIT\)"):
        solve(parse_scenario_text(walk_at(0.1)), method=method)


def test_fppsca_needs_more_than_aqp() -> None:
    """fppsca's estimate exceeds aqp's at every size (it keeps facets and cones per point and sample)."""
    for intervals in (45, 4500, 100_000):
        assert FPPSCA_MEMORY.bytes(intervals, 8) > AQP_MEMORY.bytes(intervals, 8)


@pytest.mark.parametrize(("text", "value"), [("4G", 4 * 2**30), ("512M", 512 * 2**20), ("2.5GiB", 2.5 * 2**30)])
def test_sizes_read_as_bytes(text: str, value: float) -> None:
    """Sizes in the budget variable read with binary units."""
    assert parse_bytes(text) == value


@pytest.mark.parametrize("text", ["lots", "-1G", "0", "G"])
def test_a_bad_size_is_an_option_error(text: str) -> None:
    """A budget that is not a positive size is refused, naming the variable."""
    with pytest.raises(OptionError, match=MEMORY_VARIABLE):
        parse_bytes(text)
