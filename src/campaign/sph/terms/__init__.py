"""The physics terms of the delta-LES-SPH model, one small inlined numba function per pair term.

``continuity`` (mass, quasi-Lagrangian terms, the density diffusion variants), ``momentum``
(pressure with the optional tensile switch, viscous term with its K convention, quasi-Lagrangian
terms), ``les`` (strain rate, Smagorinsky, van Driest, dynamic diffusion coefficient),
``shifting`` (Sun et al. 2019 law, clip, free-surface projection) and ``forcing`` (the tank-frame
body force and the ghost pressure it implies). The fused sweeps in ``campaign.sph.sweeps`` call them.
"""
