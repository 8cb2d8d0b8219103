"""Run file: one scene, one model, probe series as a CF-1.11 ``timeSeries`` netCDF.

Schema (docs/data.md 1, "Run file"): dims ``probe`` and ``time``; coords ``time`` (s from the
start of motion), ``probe`` (names, ``cf_role = timeseries_id``), ``probe_x(probe)`` (m from the
left wall) and the scalar coords ``amplitude`` (A/L) and ``period_ratio`` (T/T1), so that runs
combine by coordinates; ``eta(probe, time)`` = (h_probe - h)/L and ``tank_x(time)`` (m). Global
attributes carry the scene, the model and every setting (``settings_json`` holds them exactly), so
the file alone reproduces the run.

Solver diagnostics (time step, max |drho/rho0|, kinetic energy, ...) live on their own coarse
axis ``diagnostic_time`` (s), as variables ``diagnostic_<name>``, apart from the probe series.

A modal run also stores its final state, ``end_beta(mode)`` (m) and ``end_rate(mode)`` (m/s), from
which ``campaign run --start-from`` continues it; a continued run's attributes say where it
started (``start_from_run``, ``start_from_fingerprint``, ``start_from_time``) and its sway's
phase and previous sine (``sway_phase``, ``previous_amplitude``, ``previous_period``).
"""

from __future__ import annotations

import json
import logging
import math
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import xarray as xr

from campaign import __version__
from campaign.errors import RunFileError
from campaign.io.atomic import write_atomic
from campaign.scene import Probe, Scene, Sway, Tank

__all__ = [
    "MODELS",
    "REQUIRED_RUN_ATTRS",
    "DIAGNOSTIC_ATTRS",
    "build_run_dataset",
    "scene_from_attrs",
    "settings_from_attrs",
    "read_end_state",
    "read_diagnostics",
    "write_netcdf",
    "load_netcdf",
    "read_run",
    "run_file_header",
    "BRANCHES",
]

BRANCHES = ("from_rest", "up", "down")
"""How a run started: from rest, or continued in an up or down sweep (run-file attribute ``branch``)."""

MODELS = ("linear", "modal", "sph")
"""Models a run file may come from (attribute ``model``)."""

log = logging.getLogger(__name__)

REQUIRED_RUN_ATTRS = (
    "model", "amplitude", "period_ratio", "period", "tank_length", "tank_height", "fill_depth",
    "gravity", "ramp_periods", "status", "campaign_version",
)

DIAGNOSTIC_ATTRS: dict[str, dict[str, str]] = {
    "dt": {"long_name": "last solver time step before the sample (shortened to land on it)", "units": "s"},
    "dt_acoustic": {"long_name": "acoustic bound on the time step", "units": "s"},
    "dt_force": {"long_name": "acceleration bound on the time step", "units": "s"},
    "dt_viscous": {"long_name": "viscous bound on the time step (physical, eddy and artificial viscosity)", "units": "s"},
    "dt_diffusion": {"long_name": "density-diffusion bound on the time step", "units": "s"},
    "max_density_deviation": {"long_name": "maximum over the fluid of |rho - rho0| / rho0", "units": "1"},
    "max_speed": {"long_name": "maximum particle speed relative to the tank", "units": "m s-1"},
    "kinetic_energy": {"long_name": "kinetic energy of the fluid relative to the tank, per unit width", "units": "J m-1"},
    "potential_energy": {"long_name": "gravitational potential energy of the fluid above the bottom, per unit width",
                         "units": "J m-1"},
    "compressible_energy": {"long_name": "elastic (compression) energy of the weakly compressible fluid, per unit width",
                            "units": "J m-1"},
    "frame_work": {"long_name": "work done on the fluid by the tank-frame body force since t = 0, per unit width",
                   "units": "J m-1"},
    "volume": {"long_name": "fluid volume (area of the 2D fluid) from the particle masses and densities",
               "units": "m2"},
    "mass_ratio_min": {"long_name": "smallest particle mass over its initial mass (sph mass_flux)", "units": "1"},
    "mass_ratio_max": {"long_name": "largest particle mass over its initial mass (sph mass_flux)", "units": "1"},
    "free_surface_particles": {"long_name": "fluid particles flagged as free surface", "units": "1"},
    "ghost_particles": {"long_name": "mirror ghost particles beyond the walls", "units": "1"},
    "neighbours_per_particle": {"long_name": "neighbour candidates per fluid particle", "units": "1"},
    "evaluations": {"long_name": "right-hand-side evaluations in the solver process that wrote the sample",
                    "units": "1"},
    "neighbour_builds": {"long_name": "neighbour-list builds in the solver process that wrote the sample",
                         "units": "1"},
    "wall_reflections": {"long_name": "fluid particles mirrored back through a wall since t = 0 (sph wall_crossing)",
                         "units": "1"},
    **{f"energy_{term}": {"long_name": f"work done on the fluid by {what} since t = 0, per unit width "
                                       "(energy budget, docs/solver.md 14)", "units": "J m-1"}
       for term, what in (
           ("pressure", "pressure and compressibility over fluid pairs (reversible: round-off)"),
           ("wall_pressure", "pressure and compressibility over the wall ghost pairs"),
           ("laminar_viscosity", "the laminar viscosity over fluid pairs"),
           ("eddy_viscosity", "the LES eddy viscosity over fluid pairs"),
           ("artificial_viscosity", "the artificial viscosity over fluid pairs"),
           ("wall_viscosity", "the laminar and artificial viscosity over the wall ghost pairs"),
           ("wall_eddy_viscosity", "the LES eddy viscosity over the wall ghost pairs"),
           ("density_diffusion", "density diffusion"),
           ("shifting", "particle shifting (quasi-Lagrangian terms and transport)"),
           ("mass_flux", "the particle masses' flux (sph mass_flux)"),
           ("frame", "the tank-frame body force (stage quadrature)"),
       )},
}
"""CF attributes of the known diagnostics series (name without the ``diagnostic_`` prefix)."""


def _diagnostic_vars(diagnostics: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """Coordinates and variables of the diagnostics series (``diagnostics["time"]`` is their axis)."""
    if "time" not in diagnostics:
        raise RunFileError("diagnostics lack their 'time' axis")
    t = np.asarray(diagnostics["time"], dtype=float)
    coords = {"diagnostic_time": ("diagnostic_time", t, {
        "long_name": "time of the solver diagnostics since the start of motion", "units": "s",
    })}
    data: dict[str, Any] = {}
    for name, values in diagnostics.items():
        if name == "time":
            continue
        values = np.asarray(values)
        if values.shape != t.shape:
            raise RunFileError(f"diagnostic {name!r} has shape {values.shape}, its time axis {t.shape}")
        meta = DIAGNOSTIC_ATTRS.get(name)
        if meta is None:  # a diagnostic the solver added since: keep it, say what is missing
            log.warning("diagnostic %r has no units in campaign.io.runfile.DIAGNOSTIC_ATTRS", name)
            meta = {"long_name": f"solver diagnostic {name.replace('_', ' ')} (units not recorded)"}
        data[f"diagnostic_{name}"] = ("diagnostic_time", values, dict(meta))
    return coords, data


def read_diagnostics(ds: xr.Dataset) -> dict[str, np.ndarray]:
    """The solver diagnostics of a run file's dataset by name, ``time`` their axis (s): the inverse
    of what ``build_run_dataset(diagnostics=...)`` writes; empty when the run has none."""
    if "diagnostic_time" not in ds.coords:
        return {}
    out = {"time": ds["diagnostic_time"].values}
    for name in ds.data_vars:
        if name.startswith("diagnostic_"):
            out[name[len("diagnostic_"):]] = ds[name].values
    return out


def _attr_value(value: Any) -> Any:
    """A netCDF-storable form of a setting: bools and None become strings, sequences arrays."""
    if isinstance(value, bool) or value is None:
        return str(value).lower()
    if isinstance(value, (int, float, str, np.integer, np.floating)):
        return value
    if isinstance(value, (list, tuple)) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        return np.asarray(value)
    return json.dumps(value, sort_keys=True)


def build_run_dataset(
    scene: Scene,
    model: str,
    time: np.ndarray,
    eta: np.ndarray,
    settings: Mapping[str, Any] | None = None,
    status: str = "ok",
    extra_attrs: Mapping[str, Any] | None = None,
    diagnostics: Mapping[str, Any] | None = None,
    end_state: Mapping[str, Any] | None = None,
) -> xr.Dataset:
    """Assemble a run file's dataset.

    ``time`` (s, shape (nt,)) counts from the start of motion; ``eta`` (shape (n_probes, nt)) is
    the dimensionless elevation in the order of ``scene.probes``. ``settings`` are the model's
    resolved settings (flat keys), written as ``settings_json`` and as one attribute each.
    ``diagnostics`` maps names of DIAGNOSTIC_ATTRS (plus ``time``, their own axis) to 1D arrays.
    ``status`` is "ok" or the reason the run stopped; ``extra_attrs`` adds global attributes.
    ``end_state`` (modal: ``beta`` in m and ``rate`` in m/s, one value per mode) is the model's
    state at the last sample, written as ``end_beta(mode)`` and ``end_rate(mode)``.
    """
    if model not in MODELS:
        raise RunFileError(f"model = {model!r}: must be one of {', '.join(MODELS)}")
    time = np.asarray(time, dtype=float)
    eta = np.asarray(eta, dtype=float)
    if eta.shape != (len(scene.probes), time.size):
        raise RunFileError(f"eta has shape {eta.shape}, expected {(len(scene.probes), time.size)}")
    settings = dict(settings or {})
    diag_coords, diag_vars = _diagnostic_vars(diagnostics) if diagnostics else ({}, {})
    ds = xr.Dataset(
        data_vars={
            "eta": (("probe", "time"), eta, {
                "long_name": "free-surface elevation at the probe, (h_probe - h) / L",
                "standard_name": "sea_surface_height_above_mean_sea_level",
                "units": "1",
                "coordinates": "probe_x amplitude period_ratio",
            }),
            "tank_x": ("time", scene.tank_displacement(time), {
                "long_name": "sway displacement of the tank, positive to the right",
                "units": "m",
            }),
            **diag_vars,
            **_end_state_vars(end_state),
        },
        coords={
            "time": ("time", time, {
                "long_name": "time since the start of motion", "units": "s", "axis": "T",
                "standard_name": "time",
            }),
            "probe": ("probe", np.array(scene.probe_names, dtype=object), {
                "long_name": "wave probe name (cm from the left wall)", "cf_role": "timeseries_id",
            }),
            "probe_x": ("probe", scene.probe_positions, {
                "long_name": "probe distance from the left wall", "units": "m",
            }),
            "amplitude": ((), scene.sway.amplitude_ratio, {
                "long_name": "sway amplitude over tank length, A/L", "units": "1",
            }),
            "period_ratio": ((), scene.period_ratio, {
                "long_name": "sway period over first natural period, T/T1", "units": "1",
            }),
            **diag_coords,
        },
    )
    now = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    ds.attrs = {
        "Conventions": "CF-1.11",
        "featureType": "timeSeries",
        "title": f"{model} run: A/L = {scene.sway.amplitude_ratio:g}, T/T1 = {scene.period_ratio:.6g}",
        "model": model,
        "amplitude": scene.sway.amplitude_ratio,
        "period_ratio": scene.period_ratio,
        "period": scene.sway.period,
        "first_natural_period": scene.natural_period(1),
        "tank_length": scene.tank.length,
        "tank_height": scene.tank.height,
        "fill_depth": scene.tank.fill_depth,
        "gravity": scene.gravity,
        "ramp_periods": scene.sway.ramp_periods,
        **_sway_attrs(scene.sway),
        "status": status,
        "campaign_version": __version__,
        "source": f"campaign {__version__} ({model} model)",
        "history": f"{now} created by campaign {__version__}",
        "settings_json": json.dumps(settings, sort_keys=True),
    }
    for key, value in settings.items():
        ds.attrs[f"setting_{key}"] = _attr_value(value)
    for key, value in (extra_attrs or {}).items():
        ds.attrs[key] = _attr_value(value)
    return ds


_END_STATE = {
    "beta": {"long_name": "modal amplitude beta_n at the last sample", "units": "m"},
    "rate": {"long_name": "modal rate d(beta_n)/dt at the last sample", "units": "m s-1"},
}


def _end_state_vars(end_state: Mapping[str, Any] | None) -> dict[str, Any]:
    if not end_state:
        return {}
    unknown = set(end_state) - set(_END_STATE)
    if unknown:
        raise RunFileError(f"end state {sorted(unknown)}: known are {', '.join(_END_STATE)}")
    out = {}
    for name, values in end_state.items():
        values = np.asarray(values, dtype=float)
        out[f"end_{name}"] = xr.Variable(("mode",), values, _END_STATE[name])
    return out


def read_end_state(ds: xr.Dataset) -> dict[str, np.ndarray] | None:
    """The model state a run file stored at its end (``beta``, ``rate``), or None without one."""
    if not all(f"end_{name}" in ds for name in _END_STATE):
        return None
    return {name: np.asarray(ds[f"end_{name}"].values, dtype=float) for name in _END_STATE}


def _sway_attrs(sway: Sway) -> dict[str, Any]:
    """A continued run's sway beyond A, T and the ramp: its phase (rad) and previous sine."""
    attrs: dict[str, Any] = {}
    if sway.phase != 0.0 or sway.previous is not None:
        attrs["sway_phase"] = sway.phase
    if sway.previous is not None:
        attrs.update(previous_amplitude=sway.previous.amplitude_ratio, previous_period=sway.previous.period,
                     previous_phase=sway.previous.phase)
    return attrs


def scene_from_attrs(attrs: Mapping[str, Any], probe_names, probe_x) -> Scene:
    """Rebuild the Scene a run file was made from (its attributes and probe coordinates)."""
    tank = Tank(float(attrs["tank_length"]), float(attrs["tank_height"]), float(attrs["fill_depth"]))
    previous = None
    if "previous_period" in attrs:
        previous = Sway(float(attrs["previous_amplitude"]), float(attrs["previous_period"]),
                        phase=float(attrs["previous_phase"]))
    sway = Sway(float(attrs["amplitude"]), float(attrs["period"]), float(attrs["ramp_periods"]),
                phase=float(attrs.get("sway_phase", 0.0)), previous=previous)
    probes = tuple(Probe(str(n), float(x)) for n, x in zip(probe_names, probe_x))
    return Scene(tank=tank, sway=sway, probes=probes, gravity=float(attrs["gravity"]))


def settings_from_attrs(attrs: Mapping[str, Any]) -> dict[str, Any]:
    """The model settings a run file was made with (exact, from ``settings_json``)."""
    return json.loads(attrs.get("settings_json", "{}"))


def _encoding(ds: xr.Dataset) -> dict[str, dict[str, Any]]:
    enc: dict[str, dict[str, Any]] = {}
    for name, var in ds.variables.items():
        if var.dtype.kind == "f" and var.ndim > 0:
            enc[name] = {"zlib": True, "complevel": 4, "dtype": "float64"}
    return enc


def write_netcdf(ds: xr.Dataset, path: str | Path) -> Path:
    """Write ``ds`` to ``path`` (netCDF4, compressed) atomically; return the path."""
    enc = _encoding(ds)
    return write_atomic(Path(path), lambda tmp: ds.to_netcdf(tmp, engine="netcdf4", encoding=enc))


def load_netcdf(path: Path, kind: str) -> xr.Dataset:
    """Open the netCDF file at ``path`` fully into memory and close it.

    Raises RunFileError naming the ``kind`` of file (e.g. "run file") when it is missing or is
    not readable netCDF; the schema checks are the caller's.
    """
    if not path.is_file():
        raise RunFileError(f"{kind} {path} does not exist")
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            return ds.load()
    except (OSError, ValueError) as exc:
        raise RunFileError(f"{kind} {path} cannot be read as netCDF: {exc}") from exc


def run_file_header(path: str | Path) -> tuple[str, str] | None:
    """(``model``, ``branch``) of the run file at ``path``, from its header only (``branch``
    "from_rest" without one), or None for a netCDF file without a ``model`` attribute (another
    product, such as a WEFD or theory table: not a run file).

    Raises RunFileError naming the file when it does not exist or is not netCDF (a text file, a
    truncated write).
    """
    import netCDF4

    path = Path(path)
    if not path.is_file():
        raise RunFileError(f"run file {path} does not exist")
    try:
        with netCDF4.Dataset(path, "r") as nc:
            names = nc.ncattrs()
            if "model" not in names:
                return None
            branch = str(nc.getncattr("branch")) if "branch" in names else BRANCHES[0]
            return str(nc.getncattr("model")), branch
    except OSError as exc:
        raise RunFileError(f"{path} is not a netCDF run file ({exc.strerror or exc})") from None


def read_run(path: str | Path) -> xr.Dataset:
    """Open a run file (loaded into memory) and check it against the schema.

    Raises RunFileError naming the file and what is missing.
    """
    path = Path(path)
    ds = load_netcdf(path, "run file")
    missing = [a for a in REQUIRED_RUN_ATTRS if a not in ds.attrs]
    if missing:
        raise RunFileError(f"run file {path} lacks the attributes {', '.join(missing)}")
    for var in ("eta",):
        if var not in ds:
            raise RunFileError(f"run file {path} lacks the variable {var!r}")
    if set(ds["eta"].dims) != {"probe", "time"}:
        raise RunFileError(f"run file {path}: eta has dims {ds['eta'].dims}, expected (probe, time)")
    if not math.isfinite(float(ds.attrs["period"])):
        raise RunFileError(f"run file {path}: period attribute is not finite")
    return ds
