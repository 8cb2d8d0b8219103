# The speed-accuracy study of issue 7, sized for 2 cores: about two hours with --cores 2 when a
# one-thread N = 40 run costs 40 CPU s per simulated second, twice that on a slower host
# (config/convergence-full.yaml is the complete study, N up to 80, the balanced law at N = 40 and
# 104 periods, for a cluster).
# nocap_a01 is the reference study's uncapped dynamic density diffusion (sph.settings c_delta_cap);
# balanced10_* and balanced_* the shifting law that moves no mass net (sph.settings SHIFTING_LAWS)
# on every scene at N = 10 and 20; flow10_*, flow_* and flow40_a01 the shifting law whose velocity
# scale is read from the flow (sun2019_flow), a resolution series of its own at N = 10, 20, 40;
# massflux* the reference law with the masses carrying the shift's flux (mass_flux) at N = 10, 20,
# flowmass* the flow law with it at N = 10, 20, 40; flowband* the same with the free-surface band
# unshifted (surface_shifting: none), which slows the masses' drift (README) at N = 10, 20;
# noshift10_* and noshift_* shifting off on every scene at N = 10, 20; quiet10_a01 and quiet_a01
# shifting and LES off (what fidelity: auto gives a scene of wave slope below 0.1) at N = 10, 20;
# noles10_a01 LES off at N = 10; lesfs10_a01, lesfs_a01, lesfs40_a01 the LES strain read with free-slip
# wall ghosts at N = 10, 20, 40 (every A/L = 0.01 scene: a configuration not run where it may break a
# stated bound would pass the preset rule unjudged there).
# Scenes: A/L = 0.01 at T/T1 = 1.5 (linear regime), 1.044 (resonant peak), 0.55 (third mode);
#         A/L = 0.03 at T/T1 = 0.867 (violent).
# Protocol: 16 forcing periods from rest, the WEFD point from the maxima of the last 8. That is
# shorter than the reference study's window (about 80 periods of transient): the numbers measure the
# numerics on one fixed protocol, not the converged WEFD of each scene.
# Regions: n<N>_a01 / n<N>_a03 are the resolution series with the reference settings (N = 10, 20, 40;
# the violent scene stops at 20); each knob region changes one setting at N = 20 on the two cheap
# scenes (T/T1 = 0.55 and 1.5): its error against n20_a01 isolates the knob.
#   snakemake convergence --cores 2 --configfile config/convergence.yaml
name: convergence
periods: 16
transient_periods: 8
threads: 1
runtime: 600             # minutes per run job
mem_mb: 2000
regions:
  # --- resolution N = h/dr with the reference model (RK4, delta-LES-SPH, shifting) ---
  - {name: n10_a01, model: sph, resolution: 10, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: n10_a03, model: sph, resolution: 10, amplitude: 0.03, period_ratio: 0.867}
  - {name: n20_a01, model: sph, resolution: 20, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: n20_a03, model: sph, resolution: 20, amplitude: 0.03, period_ratio: 0.867}
  - {name: n40_a01, model: sph, resolution: 40, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  # --- one knob at a time against n20_a01 ---
  - {name: verlet_a01, model: sph, resolution: 20, numerics: {integrator: verlet}, amplitude: 0.01, period_ratio: [0.55, 1.5]}
  - {name: antuono_a01, model: sph, resolution: 20, numerics: {density_diffusion: antuono}, amplitude: 0.01, period_ratio: [0.55, 1.5]}
  - {name: molteni_a01, model: sph, resolution: 20, numerics: {density_diffusion: molteni}, amplitude: 0.01, period_ratio: [0.55, 1.5]}
  - {name: nocap_a01, model: sph, resolution: 20, numerics: {c_delta_cap: 0.0}, amplitude: 0.01, period_ratio: [0.55, 1.5]}
  - {name: noles_a01, model: sph, resolution: 20, numerics: {les: false, van_driest: false}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: noles10_a01, model: sph, resolution: 10, numerics: {les: false, van_driest: false}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: noshift_a01, model: sph, resolution: 20, numerics: {shifting: none}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: noshift_a03, model: sph, resolution: 20, numerics: {shifting: none}, amplitude: 0.03, period_ratio: 0.867}
  - {name: noshift10_a01, model: sph, resolution: 10, numerics: {shifting: none}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: noshift10_a03, model: sph, resolution: 10, numerics: {shifting: none}, amplitude: 0.03, period_ratio: 0.867}
  - {name: quiet10_a01, model: sph, resolution: 10, numerics: {shifting: none, les: false, van_driest: false}, amplitude: 0.01, period_ratio: [0.55, 1.5]}
  - {name: quiet_a01, model: sph, resolution: 20, numerics: {shifting: none, les: false, van_driest: false}, amplitude: 0.01, period_ratio: [0.55, 1.5]}
  # --- the Smagorinsky strain without the unresolved wall shear (sph.settings les_wall_strain) ---
  - {name: lesfs10_a01, model: sph, resolution: 10, numerics: {les_wall_strain: free_slip}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: lesfs_a01, model: sph, resolution: 20, numerics: {les_wall_strain: free_slip}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: lesfs40_a01, model: sph, resolution: 40, numerics: {les_wall_strain: free_slip}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  # --- the balanced shifting law on every scene, at N = 10 and 20 (a candidate default) ---
  - {name: lamwall10_a01, model: sph, resolution: 10, numerics: {les_wall_stress: laminar}, amplitude: 0.01, period_ratio: 1.044}
  - {name: lamwall_a01, model: sph, resolution: 20, numerics: {les_wall_stress: laminar}, amplitude: 0.01, period_ratio: 1.044}
  - {name: lamwall40_a01, model: sph, resolution: 40, numerics: {les_wall_stress: laminar}, amplitude: 0.01, period_ratio: 1.044}
  - {name: balanced10_a01, model: sph, resolution: 10, numerics: {shifting: sun2019_balanced}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: balanced10_a03, model: sph, resolution: 10, numerics: {shifting: sun2019_balanced}, amplitude: 0.03, period_ratio: 0.867}
  - {name: balanced_a01, model: sph, resolution: 20, numerics: {shifting: sun2019_balanced}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: balanced_a03, model: sph, resolution: 20, numerics: {shifting: sun2019_balanced}, amplitude: 0.03, period_ratio: 0.867}
  # --- the shifting law with its velocity scale read from the flow (sph.settings SHIFTING_LAWS) ---
  - {name: flow10_a01, model: sph, resolution: 10, numerics: {shifting: sun2019_flow}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: flow10_a03, model: sph, resolution: 10, numerics: {shifting: sun2019_flow}, amplitude: 0.03, period_ratio: 0.867}
  - {name: flow_a01, model: sph, resolution: 20, numerics: {shifting: sun2019_flow}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: flow_a03, model: sph, resolution: 20, numerics: {shifting: sun2019_flow}, amplitude: 0.03, period_ratio: 0.867}
  - {name: flow40_a01, model: sph, resolution: 40, numerics: {shifting: sun2019_flow}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  # --- the masses carrying the shift's flux (delta-ALE-SPH, sph.settings mass_flux) ---
  - {name: massflux10_a01, model: sph, resolution: 10, numerics: {mass_flux: true}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: massflux10_a03, model: sph, resolution: 10, numerics: {mass_flux: true}, amplitude: 0.03, period_ratio: 0.867}
  - {name: massflux_a01, model: sph, resolution: 20, numerics: {mass_flux: true}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: massflux_a03, model: sph, resolution: 20, numerics: {mass_flux: true}, amplitude: 0.03, period_ratio: 0.867}
  - {name: flowmass10_a01, model: sph, resolution: 10, numerics: {shifting: sun2019_flow, mass_flux: true}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: flowmass10_a03, model: sph, resolution: 10, numerics: {shifting: sun2019_flow, mass_flux: true}, amplitude: 0.03, period_ratio: 0.867}
  - {name: flowmass_a01, model: sph, resolution: 20, numerics: {shifting: sun2019_flow, mass_flux: true}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: flowmass_a03, model: sph, resolution: 20, numerics: {shifting: sun2019_flow, mass_flux: true}, amplitude: 0.03, period_ratio: 0.867}
  - {name: flowmass40_a01, model: sph, resolution: 40, numerics: {shifting: sun2019_flow, mass_flux: true}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: flowband10_a01, model: sph, resolution: 10, numerics: {shifting: sun2019_flow, mass_flux: true, surface_shifting: none}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: flowband10_a03, model: sph, resolution: 10, numerics: {shifting: sun2019_flow, mass_flux: true, surface_shifting: none}, amplitude: 0.03, period_ratio: 0.867}
  - {name: flowband_a01, model: sph, resolution: 20, numerics: {shifting: sun2019_flow, mass_flux: true, surface_shifting: none}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: flowband_a03, model: sph, resolution: 20, numerics: {shifting: sun2019_flow, mass_flux: true, surface_shifting: none}, amplitude: 0.03, period_ratio: 0.867}
  - {name: noskin_a01, model: sph, resolution: 20, numerics: {neighbour_skin: 0.0}, amplitude: 0.01, period_ratio: [0.55, 1.5]}
  # --- the theory models and the automatic fidelity choice (SPH ceiling N = 20) on the same scenes ---
  - {name: modal_a01, model: modal, numerics: {damping: 0.01}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: modal_a03, model: modal, numerics: {damping: 0.01}, amplitude: 0.03, period_ratio: 0.867}
  - {name: auto_a01, model: sph, resolution: 20, fidelity: auto, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: auto_a03, model: sph, resolution: 20, fidelity: auto, amplitude: 0.03, period_ratio: 0.867}
theory:
  models: [linear, duffing, modal]
  period_ratio: "0.5:1.6:0.01"
  damping: 0.01
figures:
  probe: eta5
  cases:
    - {region: n40_a01, amplitude: 0.01, period_ratio: 1.044}
    - {region: n20_a03, amplitude: 0.03, period_ratio: 0.867}
