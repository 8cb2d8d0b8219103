# SPH numerics for `campaign run --model sph --numerics config/numerics/sph.yaml` (in a campaign file the same keys go, unsectioned, under a region's `numerics:`):
# every key of the solver's settings with its default, the `reference` preset. Keep only the keys
# you change; an unknown key or an out-of-range value stops the run with the key, the value and
# what is allowed. docs/solver.md gives each key's formula and source, and what it costs.
sph:
  # N = h_fill / dr (docs/solver.md 0); --resolution and a region's resolution: override it; allowed: integer 4 ... 2000
  resolution: 40
  # h / dr; R = 2h; allowed: 1 ... 4
  smoothing_ratio: 2.0
  # rho0 (kg/m^3); allowed: 1e-3 ... 1e5
  density: 1000.0
  # kinematic nu (m^2/s); allowed: 0 ... 1
  viscosity: 1.0e-06
  # c0 (m/s); 0: `sound_speed_factor * max(velocity_scale, sqrt(g h_fill))` (docs/solver.md 3); allowed: 0, or 1e-3 ... 1e4
  sound_speed: 0.0
  # factor of the c0 rule and of the compressibility check (docs/solver.md 11); allowed: 1 ... 100
  sound_speed_factor: 10.0
  # a-priori U_max (m/s): c0 rule, C_sh = 2h U_max, shift clip; allowed: 1e-3 ... 100
  velocity_scale: 2.0
  # time integrator (docs/solver.md 8.1); allowed: `rk4`, `verlet`
  integrator: rk4
  # D_i variant (docs/solver.md 4.2); allowed: `none`, `molteni`, `antuono`, `les`
  density_diffusion: les
  # delta of `molteni` / `antuono`: D = delta h c0 ...; allowed: 0 ... 1
  delta: 0.1
  # C_delta of `les`: nu_delta = (C_delta l)^2 |D|; allowed: 0 ... 100
  c_delta: 6.0
  # cap of nu_delta at c_delta_cap h c0 (0: no cap); allowed: 0 ... 100
  c_delta_cap: 0.1
  # Smagorinsky eddy viscosity on; allowed: true, false
  les: true
  # C_s of nu_T = (C_s l f_vD)^2 |D|; allowed: 0 ... 1
  smagorinsky: 0.18
  # van Driest damping f_vD = 1 - exp(-y+/A+) on; allowed: true, false
  van_driest: true
  # A+; allowed: 1 ... 1000
  van_driest_a: 26.0
  # ghost velocity of the Smagorinsky strain (docs/solver.md 4.3); allowed: `no_slip`, `free_slip`
  les_wall_strain: no_slip
  # viscous stress of the wall ghost pairs (docs/solver.md 14); allowed: `ghost` (mu + rho0 nu_T), `laminar` (mu only)
  les_wall_stress: ghost
  # l / R, the LES filter length; allowed: 0.1 ... 10
  filter_length_ratio: 1.0
  # alpha of rho0 alpha h c0 pi_ij (nu_eff = alpha h c0 / 8); 0: off; allowed: 0 ... 1
  artificial_viscosity: 0.0
  # F^p = p_j - p_i where p_i < 0; allowed: true, false
  tensile_correction: false
  # shifting law (docs/solver.md 5.1); allowed: `none`, `sun2019`, `sun2019_balanced`, `sun2019_flow`
  shifting: sun2019
  # R_t of the anti-clustering weight; allowed: 0 ... 10
  shifting_rt: 0.2
  # n_t of the anti-clustering weight; allowed: integer 1 ... 16
  shifting_nt: 4
  # |du| <= shifting_clip U_max; allowed: 0 ... 10
  shifting_clip: 0.5
  # keep the shifting (ALE) terms of 4.1 and 4.3; allowed: true, false
  quasi_lagrangian: true
  # masses carry the quasi-Lagrangian flux, dm/dt = V div(rho du) (docs/solver.md 4.1); allowed: true (needs `quasi_lagrangian`), false
  mass_flux: false
  # apply the free-surface rules of 5.2; allowed: true, false
  free_surface_projection: true
  # rule in the band lambda <= 0.75 or flagged (docs/solver.md 5.2); allowed: `tangential`, `none`
  surface_shifting: tangential
  # rule for interior particles within R of a surface particle (docs/solver.md 5.2); allowed: `full`, `tangential`, `none`
  vicinity_shifting: none
  # C_a of dt = C_a l / (c0 + max|u|); allowed: 1e-4 ... 10
  cfl_acoustic: 0.6
  # C_f of dt = C_f sqrt(l / max|a|); allowed: 1e-4 ... 10
  cfl_force: 0.3
  # C_v of dt = C_v l^2 / (nu + nu_T); allowed: 1e-4 ... 10
  cfl_viscous: 0.031
  # C_d of dt = C_d l^2 / nu_delta; allowed: 1e-4 ... 10
  cfl_diffusion: 0.05
  # l of the time-step bounds; allowed: `support` (R), `smoothing` (h)
  dt_length: support
  # Verlet skin in units of R (0: rebuild at every evaluation); allowed: 0 ... 1
  neighbour_skin: 0.1
  # steps between column-by-column re-sorting in memory (0: never); allowed: integer 0 ... 1000000
  sort_interval: 50
  # initial relative velocity (docs/solver.md 1); allowed: `tank_rest`, `lab_rest`
  startup: tank_rest
  # how a probe reads the surface (docs/solver.md 9); allowed: `volume`, `threshold`
  probe_method: volume
  # colour level of the surface (`threshold` only); allowed: 0.05 ... 0.95
  probe_threshold: 0.5
  # vertical sampling step of the colour in units of dr (`threshold` only); allowed: 0.01 ... 1
  probe_step: 0.25
  # what a particle crossing a mirror wall does (docs/solver.md 7.1); allowed: `reflect`, `stop`
  wall_crossing: reflect
  # fail when sound_speed_factor max(|u|, sqrt(p/rho0)) > margin c0; allowed: 1 ... 100
  compressibility_margin: 1.5
  # fail when the dt bound < min_dt_ratio h / c0; allowed: 0 ... 1
  min_dt_ratio: 0.05
  # where the solver runs (docs/solver.md 15): `cuda` needs the extra `.[cuda]` and a GPU; the same physics, not in the run id; allowed: `cpu`, `cuda`
  backend: cpu
