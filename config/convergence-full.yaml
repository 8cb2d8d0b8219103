# The speed-accuracy study of issue 7: the four convergence scenes, one region per knob value.
#   A/L = 0.01 at T/T1 = 1.5 (linear regime), 1.044 (resonant peak), 0.55 (third mode);
#   A/L = 0.03 at T/T1 = 0.867 (violent).
# A region is a product grid, so each knob value has two regions: <knob>_a01 (the three A/L = 0.01
# scenes) and <knob>_a03 (the A/L = 0.03 scene). Each region's WEFD table (results/convergence/
# wefd/<region>.nc) gives eta5 mean/std of the maxima and the regime; each run's benchmark file
# (results/convergence/benchmarks/run/sph/*.tsv) its wall/CPU seconds and peak memory.
# Cost: an SPH run scales like N^3; N = 20 takes minutes per 30 periods on one core, so this
# campaign (N up to 80, 104 periods) is hours to days: run it on a cluster (workflow/profiles/slurm).
#   snakemake convergence --profile workflow/profiles/slurm --configfile config/convergence-full.yaml
# config/convergence.yaml is the affordable version measured on 2 cores (N <= 40, 16 periods: too short for a regime label).
name: convergence-full
periods: 104             # forcing periods: the WEFD window is the last 24, the fewest the regime
                         # classifier takes (analysis.regimes min_periods), so each row has a label
transient_periods: 80
threads: 1
runtime: 1440            # minutes per run job (N = 80 is the long one)
mem_mb: 4000
regions:
  # --- resolution N = h/dr with the reference model (RK4, delta-LES-SPH, shifting) ---
  - {name: n10_a01, model: sph, resolution: 10, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: n10_a03, model: sph, resolution: 10, amplitude: 0.03, period_ratio: 0.867}
  - {name: n20_a01, model: sph, resolution: 20, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: n20_a03, model: sph, resolution: 20, amplitude: 0.03, period_ratio: 0.867}
  - {name: n40_a01, model: sph, resolution: 40, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: n40_a03, model: sph, resolution: 40, amplitude: 0.03, period_ratio: 0.867}
  - {name: n80_a01, model: sph, resolution: 80, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: n80_a03, model: sph, resolution: 80, amplitude: 0.03, period_ratio: 0.867}
  # --- one knob at a time against the reference at N = 40 ---
  - {name: verlet_a01, model: sph, resolution: 40, numerics: {integrator: verlet}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: verlet_a03, model: sph, resolution: 40, numerics: {integrator: verlet}, amplitude: 0.03, period_ratio: 0.867}
  - {name: antuono_a01, model: sph, resolution: 40, numerics: {density_diffusion: antuono}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: antuono_a03, model: sph, resolution: 40, numerics: {density_diffusion: antuono}, amplitude: 0.03, period_ratio: 0.867}
  - {name: molteni_a01, model: sph, resolution: 40, numerics: {density_diffusion: molteni}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: molteni_a03, model: sph, resolution: 40, numerics: {density_diffusion: molteni}, amplitude: 0.03, period_ratio: 0.867}
  - {name: noles_a01, model: sph, resolution: 40, numerics: {les: false, van_driest: false}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: noles_a03, model: sph, resolution: 40, numerics: {les: false, van_driest: false}, amplitude: 0.03, period_ratio: 0.867}
  - {name: noshift_a01, model: sph, resolution: 40, numerics: {shifting: none}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: noshift_a03, model: sph, resolution: 40, numerics: {shifting: none}, amplitude: 0.03, period_ratio: 0.867}
  - {name: noskin_a01, model: sph, resolution: 40, numerics: {neighbour_skin: 0.0}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: noskin_a03, model: sph, resolution: 40, numerics: {neighbour_skin: 0.0}, amplitude: 0.03, period_ratio: 0.867}
  - {name: nocap_a01, model: sph, resolution: 40, numerics: {c_delta_cap: 0.0}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: nocap_a03, model: sph, resolution: 40, numerics: {c_delta_cap: 0.0}, amplitude: 0.03, period_ratio: 0.867}
  - {name: balanced_a01, model: sph, resolution: 40, numerics: {shifting: sun2019_balanced}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: balanced_a03, model: sph, resolution: 40, numerics: {shifting: sun2019_balanced}, amplitude: 0.03, period_ratio: 0.867}
  # --- the shifting law with its velocity scale read from the flow: a resolution series of its own ---
  - {name: flow20_a01, model: sph, resolution: 20, numerics: {shifting: sun2019_flow}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: flow20_a03, model: sph, resolution: 20, numerics: {shifting: sun2019_flow}, amplitude: 0.03, period_ratio: 0.867}
  - {name: flow_a01, model: sph, resolution: 40, numerics: {shifting: sun2019_flow}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: flow_a03, model: sph, resolution: 40, numerics: {shifting: sun2019_flow}, amplitude: 0.03, period_ratio: 0.867}
  - {name: flow80_a01, model: sph, resolution: 80, numerics: {shifting: sun2019_flow}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: flow80_a03, model: sph, resolution: 80, numerics: {shifting: sun2019_flow}, amplitude: 0.03, period_ratio: 0.867}
  # --- the masses carrying the shift's flux (delta-ALE-SPH, sph.settings mass_flux): a resolution series ---
  - {name: massflux20_a01, model: sph, resolution: 20, numerics: {mass_flux: true}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: massflux20_a03, model: sph, resolution: 20, numerics: {mass_flux: true}, amplitude: 0.03, period_ratio: 0.867}
  - {name: massflux_a01, model: sph, resolution: 40, numerics: {mass_flux: true}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: massflux_a03, model: sph, resolution: 40, numerics: {mass_flux: true}, amplitude: 0.03, period_ratio: 0.867}
  - {name: massflux80_a01, model: sph, resolution: 80, numerics: {mass_flux: true}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  # --- the flow law with the mass flux ---
  - {name: flowmass20_a01, model: sph, resolution: 20, numerics: {shifting: sun2019_flow, mass_flux: true}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: flowmass20_a03, model: sph, resolution: 20, numerics: {shifting: sun2019_flow, mass_flux: true}, amplitude: 0.03, period_ratio: 0.867}
  - {name: flowmass_a01, model: sph, resolution: 40, numerics: {shifting: sun2019_flow, mass_flux: true}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: flowmass_a03, model: sph, resolution: 40, numerics: {shifting: sun2019_flow, mass_flux: true}, amplitude: 0.03, period_ratio: 0.867}
  - {name: flowmass80_a01, model: sph, resolution: 80, numerics: {shifting: sun2019_flow, mass_flux: true}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  # --- the Smagorinsky strain read with free-slip wall ghosts (sph.settings les_wall_strain): a resolution series ---
  - {name: lesfs20_a01, model: sph, resolution: 20, numerics: {les_wall_strain: free_slip}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: lesfs20_a03, model: sph, resolution: 20, numerics: {les_wall_strain: free_slip}, amplitude: 0.03, period_ratio: 0.867}
  - {name: lesfs_a01, model: sph, resolution: 40, numerics: {les_wall_strain: free_slip}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: lesfs_a03, model: sph, resolution: 40, numerics: {les_wall_strain: free_slip}, amplitude: 0.03, period_ratio: 0.867}
  - {name: lesfs80_a01, model: sph, resolution: 80, numerics: {les_wall_strain: free_slip}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  # --- the theory models and the automatic fidelity choice on the same scenes ---
  - {name: modal_a01, model: modal, numerics: {damping: 0.01}, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: modal_a03, model: modal, numerics: {damping: 0.01}, amplitude: 0.03, period_ratio: 0.867}
  - {name: auto_a01, model: sph, resolution: 40, fidelity: auto, amplitude: 0.01, period_ratio: [0.55, 1.044, 1.5]}
  - {name: auto_a03, model: sph, resolution: 40, fidelity: auto, amplitude: 0.03, period_ratio: 0.867}
theory:
  models: [linear, duffing, modal]
  period_ratio: "0.5:1.6:0.01"
  damping: 0.01
figures:
  probe: eta5
  cases:
    - {region: n40_a01, amplitude: 0.01, period_ratio: 1.044}
    - {region: n40_a03, amplitude: 0.03, period_ratio: 0.867}
