"""The CUDA backend of the SPH solver (``sph: {backend: cuda}``; docs/solver.md 15).

Imported only when a Simulation asks for ``backend: cuda`` (``campaign.sph.solver`` imports it
lazily), so a machine without numba-cuda imports the rest of the package. ``require()`` checks what
the backend needs and raises one clear InputError otherwise; ``DeviceRun`` (``sph.cuda.backend``)
keeps the particles on the device for the whole run.
"""

from __future__ import annotations

from campaign.errors import InputError

__all__ = ["require", "device_name"]


def require() -> str:
    """The name of the GPU the backend will use; InputError naming ``sph.backend`` when numba-cuda
    is not installed, or when it finds no usable GPU (no driver, no device, no CUDA toolkit)."""
    try:  # numba's own deprecated numba.cuda is not enough: the kernels are written for numba-cuda
        import numba_cuda  # noqa: F401
        from numba import cuda
    except ImportError as exc:
        raise InputError("sph.backend", "cuda", f"needs numba-cuda: install the optional extra "
                                                f"'.[cuda]' ({exc})") from None
    try:
        available = cuda.is_available()
    except Exception as exc:  # a broken driver or toolkit raises instead of answering
        raise InputError("sph.backend", "cuda", f"needs a CUDA GPU and driver: numba-cuda failed to "
                                                f"query them ({type(exc).__name__}: {exc})") from None
    if not available:
        raise InputError("sph.backend", "cuda", "needs a CUDA GPU, its driver and the CUDA toolkit "
                                                "(NVVM): numba-cuda found none on this machine; use "
                                                "sph.backend: cpu")
    return device_name()


def device_name() -> str:
    """The current CUDA device's name (the simulator's when NUMBA_ENABLE_CUDASIM=1)."""
    from numba import cuda

    if cuda.config.ENABLE_CUDASIM:  # NUMBA_ENABLE_CUDASIM=1: numba's CUDA simulator, on the CPU
        return "numba CUDA simulator"
    name = cuda.get_current_device().name
    return name.decode() if isinstance(name, bytes) else str(name)
