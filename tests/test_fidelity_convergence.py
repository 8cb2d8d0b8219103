"""Convergence table: Richardson extrapolation and observed order on known power laws."""

import math

import numpy as np
import pytest
import xarray as xr

from campaign.errors import InputError
from campaign.fidelity.convergence import convergence_table, richardson, run_cpu_seconds


@pytest.mark.parametrize("order", [1.0, 1.5, 2.0])
def test_richardson_recovers_a_power_law(order):
    f_inf, c = 0.05, 0.2
    ns = [10, 20, 40, 80]
    values = [f_inf + c * n**-order for n in ns]
    r = richardson(ns, values)
    assert r.ratio == 2.0
    assert r.order == pytest.approx(order, rel=1e-10)
    assert r.extrapolated == pytest.approx(f_inf, rel=1e-10)


def test_richardson_refuses_what_it_cannot_do():
    assert math.isnan(richardson([10, 20, 40], [1.0, 1.2, 1.1]).order)  # not monotone
    with pytest.raises(InputError, match="refinement ratio"):
        richardson([10, 20, 50], [1.0, 1.1, 1.15])
    with pytest.raises(InputError, match="three"):
        richardson([10, 20], [1.0, 1.1])


def _table(mean, ratios=(1.044, 1.5)):
    shape = (1, len(ratios), 2)
    values = np.broadcast_to(np.asarray(mean, float)[None, :, None], shape).copy()
    return xr.Dataset(
        {"eta_max_mean": (("amplitude", "period_ratio", "probe"), values),
         "eta_max_std": (("amplitude", "period_ratio", "probe"), np.zeros(shape)),
         "regime": (("amplitude", "period_ratio"), np.full(shape[:2], "periodic-monochromatic", object))},
        coords={"amplitude": [0.01], "period_ratio": list(ratios), "probe": ["eta1", "eta5"]},
    )


def test_table_errors_and_costs():
    f = lambda n, ratio: (0.1 if ratio < 1.2 else 0.01) * (1 + 3.0 / n**2)  # noqa: E731
    tables = {f"n{n}_a01": _table([f(n, 1.044), f(n, 1.5)]) for n in (10, 20, 40)}
    tables["verlet_a01"] = _table([0.11, 0.0101])
    tables["verlet_a01"]["bounds_broken"] = (("amplitude", "period_ratio"),
                                             np.array([["none", "energy_budget_fraction"]], dtype=object))
    costs = {("n20_a01", 0.01, 1.044): (7.7, 120.0, 3.2e6), ("n10_a01", 0.01, 1.5): (1.2, 90.0)}
    ds = convergence_table(tables, costs)
    rows = {(str(g), float(r)): i for i, (g, r) in enumerate(zip(ds["region"].values, ds["period_ratio"].values))}
    i = rows[("n10_a01", 1.044)]
    assert float(ds["error_finest"][i]) == pytest.approx(f(10, 1.044) / f(40, 1.044) - 1, rel=1e-12)
    assert float(ds["error_richardson"][i]) == pytest.approx(3.0 / 100, rel=1e-9)
    assert float(ds["observed_order"][i]) == pytest.approx(2.0, rel=1e-9)
    v = rows[("verlet_a01", 1.5)]
    assert float(ds["error_richardson"][v]) == pytest.approx(0.0101 / 0.01 - 1, rel=1e-9)
    assert int(ds["resolution"][v]) == -1
    assert ds["bounds_broken"].values[v] == "energy_budget_fraction" and ds["bounds_broken"].values[i] == ""
    assert float(ds["cost"][rows[("n20_a01", 1.044)]]) == 7.7 and math.isnan(float(ds["cost"][i]))
    assert float(ds["work"][rows[("n20_a01", 1.044)]]) == 3.2e6
    assert float(ds["cost"][rows[("n10_a01", 1.5)]]) == 1.2 and math.isnan(float(ds["work"][rows[("n10_a01", 1.5)]]))
    with pytest.raises(InputError, match="probe"):
        convergence_table(tables, costs, probe="eta50")


def test_run_cpu_seconds_counts_every_session_of_a_resumed_run():
    # the run file's all-session CPU time wins over the last job's benchmark
    assert run_cpu_seconds({"cpu_time": 1800.0, "resumed_from_time": 8.3, "wall_time": 1812.0}, 400.0, 410.0) \
        == (1800.0, "run file")
    # a resumed file without it: its all-session wall time at the last job's CPU share
    cpu, source = run_cpu_seconds({"resumed_from_time": 8.3, "wall_time": 1812.0}, 400.0, 410.0)
    assert source == "estimated from the wall time" and cpu == pytest.approx(1812.0 * 400.0 / 410.0)
    # a run in one job (or a theory run, or no run file): the benchmark is the whole cost
    assert run_cpu_seconds({"resumed_from_time": 0.0, "wall_time": 40.0}, 38.0, 42.0) == (38.0, "benchmark")
    assert run_cpu_seconds({}, 2.5, 3.0) == (2.5, "benchmark")
