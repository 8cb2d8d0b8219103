"""The CUDA backend (docs/solver.md 15) without a GPU: numba-cuda's simulator runs its kernels.

The simulator is chosen when numba.cuda is first imported (NUMBA_ENABLE_CUDASIM), so every run of
the device path happens in a subprocess with that variable set; this process never imports
numba.cuda. The equivalence runs are those of benchmarks/gpu_check.py (its ``--parts
equivalence``), which the GPU check repeats on a real device with more steps. Its tolerance is
1e-9 of each quantity's scale (gpu_check.TOLERANCE says why); the simulator reproduces the CPU bit
for bit (measured: 0 for the particles and probes of every case, 1.6e-16 for the frame work,
whose device sum runs in another order than numpy's dot).

Times on the 2-core box with a warm numba cache: about 21 s (reference, 8 steps), 13 s (fast,
12 steps), 24 s (the other switches, 6 steps each), 37 s (blocks of threads), 10 s (restarts
across backends), 7 s (failures), 15 s (campaign run on both); the script's smoke run is
slow-marked (about 50 s).
"""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml

from campaign.config import build_run_config
from campaign.config.campaign_file import load_schema
from campaign.errors import InputError
from campaign.sph import SPHSettings
from campaign.sph.settings import BACKENDS

REPO = Path(__file__).resolve().parents[1]
GPU_CHECK = REPO / "benchmarks" / "gpu_check.py"


def _simulated(args: list[str], timeout: float = 300, simulator: bool = True) -> subprocess.CompletedProcess:
    env = {**os.environ, "NUMBA_NUM_THREADS": "1", "NUMBA_ENABLE_CUDASIM": "1" if simulator else "0"}
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, timeout=timeout, env=env,
                          cwd=REPO)


def _equivalence(cases: str, steps: int, tmp_path) -> list[dict]:
    done = _simulated([str(GPU_CHECK), "--parts", "equivalence", "--cases", cases, "--eq-resolution", "6",
                       "--eq-steps", str(steps), "--out", str(tmp_path)])
    assert done.returncode == 0, done.stdout + done.stderr
    rows = json.loads((tmp_path / "gpu_check.json").read_text())["equivalence"]
    assert [r["case"] for r in rows] == cases.split(",")
    return rows


@pytest.mark.parametrize("case, steps", [("reference", 8), ("fast", 12)])
def test_device_path_equals_the_cpu_path_under_the_simulator(case, steps, tmp_path):
    (row,) = _equivalence(case, steps, tmp_path)
    assert row["device"] == "numba CUDA simulator"
    assert row["ok"] and row["worst"] <= 1e-9, row
    for key in ("x", "y", "u", "v", "rho", "mass", "eta", "time"):
        assert row[key] == 0.0, (key, row)  # the same operations in the same order: bit for bit


def test_device_path_equals_the_cpu_path_with_the_other_switches(tmp_path):
    rows = _equivalence("reference-switches,fast-switches", 6, tmp_path)
    for row in rows:
        assert row["ok"], row
        for key in ("x", "y", "u", "v", "rho", "mass", "eta"):
            assert row[key] == 0.0, (key, row)


BLOCKS = textwrap.dedent("""
    import json, sys
    sys.path.insert(0, "benchmarks")
    from campaign.sph.cuda import backend
    from gpu_check import CASES, _run, compare

    # the device's launch shape (several blocks of several threads), not the simulator's one thread,
    # and the device's build kernels launched at every evaluation (they return when not flagged)
    backend.DeviceRun._grid = lambda self, n: (max(1, (n + 31) // 32), 32)
    init = backend.DeviceRun.__init__
    def as_on_a_device(self, sim):
        init(self, sim)
        self.gate_on_host = False
    backend.DeviceRun.__init__ = as_on_a_device
    out = {}
    for case, steps in (("fast", 3), ("reference-switches", 2)):
        preset, overrides = CASES[case]
        out[case] = compare(_run(preset, overrides, 6, steps, "cpu"), _run(preset, overrides, 6, steps, "cuda"))
    print(json.dumps(out))
""")


def test_blocks_of_threads_give_the_cpu_result_too(tmp_path):
    """Under the simulator every launch has one thread and the host skips the build kernels that
    have nothing to do. Here, as on a device, the kernels run in four blocks of 32 threads
    (barriers, shared memory, block results, atomics) and every build kernel is launched: they
    return at once between the Verlet-list rebuilds of the fast preset and rebuild at every
    evaluation (skin 0) in the switch case, with the balanced law's sums and the mass flux. The
    particles are still the CPU's bit for bit, the probes and diagnostics within round-off (the
    block sums' order; measured below 1e-15)."""
    script = tmp_path / "blocks.py"
    script.write_text(BLOCKS)
    done = _simulated([str(script)])
    assert done.returncode == 0, done.stdout + done.stderr
    for case, diff in json.loads(done.stdout.strip().splitlines()[-1]).items():
        assert all(diff[k] == 0.0 for k in ("x", "y", "u", "v", "rho", "mass", "time")), (case, diff)
        assert diff["eta"] <= 1e-12 and diff["diagnostics"] <= 1e-12, (case, diff)  # the probes' block sums


RESTART = textwrap.dedent("""
    import json, sys
    import numpy as np
    from campaign.config import build_run_config
    from campaign.io.checkpoint import load_checkpoint_for, write_checkpoint
    from campaign.sph import Simulation

    path = sys.argv[1]
    def config(backend):
        return build_run_config({"model": "sph", "amplitude": 0.01, "period_ratio": 1.044, "resolution": 6,
                                 "backend": backend}, {"sph": {"integrator": "verlet", "density_diffusion": "antuono",
                                                               "les": False, "van_driest": False, "sort_interval": 3}})
    def run(first, second, k):
        a = config(first)
        sim = Simulation(a.scene, a.settings, a.output_interval)
        for _ in range(k):
            sim.step()
        write_checkpoint(path, a.fingerprint(), a.record(), sim.get_state())
        b = config(second)
        found = load_checkpoint_for(path, b.fingerprint(), b.record())
        resumed = Simulation.from_state(b.scene, b.settings, b.output_interval, found.state)
        for _ in range(k):
            resumed.step()
        return resumed
    ref = config("cpu")
    whole = Simulation(ref.scene, ref.settings, ref.output_interval)
    for _ in range(8):
        whole.step()
    out = {"same_fingerprint": config("cpu").fingerprint() == config("cuda").fingerprint()}
    for first, second in (("cpu", "cuda"), ("cuda", "cpu")):
        sim = run(first, second, 4)
        p, q = whole.particles(), sim.particles()
        out[first + "->" + second] = {
            "steps": sim.steps, "time": sim.time - whole.time, "device": sim.device,
            "state": max(float(np.max(np.abs(p[k] - q[k]))) for k in p),
            "eta": float(np.max(np.abs(whole.series()[1] - sim.series()[1]))),
            "builds": [int(whole.diagnostics()["neighbour_builds"][-1]), int(sim.diagnostics()["neighbour_builds"][-1])],
            "budget": max(abs(float(whole.diagnostics()[k][-1] - sim.diagnostics()[k][-1]))
                          for k in whole.diagnostics() if k.startswith("energy_")),
        }
    print(json.dumps(out))
""")


def test_a_checkpoint_of_either_backend_resumes_on_the_other(tmp_path):
    script = tmp_path / "restart.py"
    script.write_text(RESTART)
    done = _simulated([str(script), str(tmp_path / "run.nc.ckpt")])
    assert done.returncode == 0, done.stdout + done.stderr
    out = json.loads(done.stdout.strip().splitlines()[-1])
    assert out["same_fingerprint"]
    for way in ("cpu->cuda", "cuda->cpu"):
        row = out[way]
        assert row["steps"] == 8 and row["time"] == 0.0, row
        assert row["state"] == 0.0 and row["eta"] == 0.0, row  # Verlet's carried rates, the lists, the budget travel
        assert row["builds"][0] == row["builds"][1] and row["budget"] == 0.0, row
    assert out["cpu->cuda"]["device"] == "numba CUDA simulator" and out["cuda->cpu"]["device"] == "cpu"


FAILURES = textwrap.dedent("""
    import json
    from campaign.errors import SolverDivergence
    from campaign.scene import Scene
    from campaign.sph import SPHSettings, Simulation

    scene = Scene.from_ratios(0.0, 1.0)
    def fail(backend, case):
        extra = {"floor": {"cfl_acoustic": 0.01, "min_dt_ratio": 0.5},
                 "compressibility": {"sound_speed": 12.0, "compressibility_margin": 1.2}}.get(case, {})
        settings = SPHSettings.preset("fast", resolution=6, backend=backend, **extra)
        sim = Simulation(scene, settings, 0.05)
        if case in ("density", "outside"):
            state = sim.get_state()
            if case == "density":
                state["rho"][7] = 1500.0
            else:
                state["u"][3], state["x"][3] = -1.0e3, 1e-4
            sim = Simulation.from_state(scene, settings, 0.05, state)
        try:
            sim.advance(0.05)
        except SolverDivergence as exc:
            return [exc.reason, exc.time, exc.step, exc.particle, len(sim.series()[0])]
        return None
    print(json.dumps({case: [fail("cpu", case), fail("cuda", case)]
                      for case in ("density", "outside", "floor", "compressibility")}))
""")


def test_failures_are_reported_as_on_the_cpu(tmp_path):
    script = tmp_path / "failures.py"
    script.write_text(FAILURES)
    done = _simulated([str(script)])
    assert done.returncode == 0, done.stdout + done.stderr
    out = json.loads(done.stdout.strip().splitlines()[-1])
    for case, (cpu, device) in out.items():
        assert cpu is not None and device == cpu, (case, cpu, device)  # reason, time, step, particle, samples


def test_campaign_run_on_the_device_writes_the_cpu_run_with_the_device_recorded(tmp_path):
    import xarray as xr

    numerics = tmp_path / "fast.yaml"
    numerics.write_text(yaml.safe_dump({"sph": {"integrator": "verlet", "density_diffusion": "antuono", "les": False,
                                                "van_driest": False}}))
    files = {}
    for backend in ("cpu", "cuda"):
        files[backend] = tmp_path / f"{backend}.nc"
        done = _simulated(["-m", "campaign", "run", "--model", "sph", "--amplitude", "0.01", "--period-ratio", "1.044",
                           "--resolution", "6", "--periods", "0.05", "--numerics", str(numerics), "--backend", backend,
                           "--quiet", "--out", str(files[backend])])
        assert done.returncode == 0, done.stdout + done.stderr
    with xr.open_dataset(files["cpu"]) as cpu, xr.open_dataset(files["cuda"]) as dev:
        assert dev.attrs["device"] == "numba CUDA simulator" and cpu.attrs["device"] == "cpu"
        assert dev.attrs["setting_backend"] == "cuda" and cpu.attrs["setting_backend"] == "cpu"
        assert dev.attrs["fingerprint"] == cpu.attrs["fingerprint"] and dev.attrs["steps"] == cpu.attrs["steps"]
        assert (dev["eta"].values == cpu["eta"].values).all()


def test_backend_is_left_out_of_the_fingerprint_and_recorded_in_the_settings():
    options = {"model": "sph", "amplitude": 0.01, "period_ratio": 1.044, "resolution": 10}
    cpu = build_run_config(options)
    cuda = build_run_config({**options, "backend": "cuda"})
    from_file = build_run_config(options, {"sph": {"backend": "cuda"}})
    assert cpu.fingerprint() == cuda.fingerprint() == from_file.fingerprint()
    assert "backend" not in cuda.record()["settings"]
    assert cuda.settings.to_dict()["backend"] == from_file.settings.backend == "cuda"
    other = build_run_config(options, {"sph": {"backend": "cuda", "delta": 0.2}})
    assert other.fingerprint() != cpu.fingerprint()  # the other settings still count


def test_bad_backend_values_name_the_key():
    with pytest.raises(InputError, match=r"sph.backend = 'gpu': one of cpu, cuda"):
        SPHSettings(backend="gpu")
    with pytest.raises(InputError, match=r"--backend = 'cuda': applies to --model sph only"):
        build_run_config({"model": "linear", "amplitude": 0.01, "period_ratio": 1.5, "backend": "cuda"})


def test_the_schema_and_the_numerics_file_know_the_backends():
    schema = load_schema(REPO / "config" / "schema.yaml")
    numerics = schema["properties"]["regions"]["items"]["properties"]["numerics"]
    assert numerics["properties"]["backend"]["enum"] == list(BACKENDS)
    assert yaml.safe_load((REPO / "config" / "numerics" / "sph.yaml").read_text())["sph"]["backend"] == "cpu"


NO_GPU = textwrap.dedent("""
    import sys
    if sys.argv[1] == "no-numba-cuda":
        sys.modules["numba_cuda"] = None  # as if the optional extra were not installed
    from campaign.cli import main
    sys.exit(main(["run", "--model", "sph", "--amplitude", "0.01", "--period-ratio", "1.044", "--resolution", "6",
                   "--periods", "0.1", "--backend", "cuda", "--quiet", "--out", sys.argv[2]]))
""")


@pytest.mark.parametrize("case, message", [
    ("no-gpu", "sph.backend = 'cuda': needs a CUDA GPU, its driver and the CUDA toolkit (NVVM): numba-cuda found "
               "none on this machine; use sph.backend: cpu"),
    ("no-numba-cuda", "sph.backend = 'cuda': needs numba-cuda: install the optional extra '.[cuda]'"),
])
def test_campaign_run_on_a_machine_without_what_cuda_needs_fails_with_one_line(case, message, tmp_path):
    script = tmp_path / "run.py"
    script.write_text(NO_GPU)
    done = _simulated([str(script), case, str(tmp_path / "run.nc")], simulator=False, timeout=120)
    if case == "no-gpu" and done.returncode == 0:
        pytest.skip("this machine has a CUDA GPU")
    assert done.returncode == 2, done.stdout + done.stderr
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and message in lines[0], done.stderr
    assert not (tmp_path / "run.nc").exists()


@pytest.mark.slow
def test_gpu_check_smoke_run_on_the_simulator_resumes_its_resonant_runs(tmp_path):
    first = _simulated(["benchmarks/gpu_check.py", "--smoke", "--out", str(tmp_path)], timeout=600)
    assert first.returncode == 0, first.stdout + first.stderr
    report = json.loads((tmp_path / "gpu_check.json").read_text())
    assert [r["ok"] for r in report["equivalence"]] == [True, True]
    assert report["throughput"][0]["ratio"] > 0
    assert {p.name for p in tmp_path.iterdir()} >= {"gpu_check.json", "table.txt", "resonant_n6a.npz",
                                                    "resonant_n6b.npz", "resonant_n6b_state.npz"}
    again = _simulated(["benchmarks/gpu_check.py", "--smoke", "--parts", "resonant", "--resume", "--out", str(tmp_path)])
    assert again.returncode == 0, again.stdout + again.stderr
    rows = json.loads((tmp_path / "gpu_check.json").read_text())["resonant"]
    assert all(r["resumed_from"] > 0 and r["steps"] == r0["steps"] for r, r0 in zip(rows, report["resonant"]))
