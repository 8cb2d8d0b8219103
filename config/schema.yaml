# JSON schema of a campaign config (config/*.yaml), checked by the Snakefile before any job runs.
# Unknown keys are errors everywhere (additionalProperties: false); defaults are written here once.
$schema: "https://json-schema.org/draft/2020-12/schema"
title: campaign config
type: object
additionalProperties: false
required: [name, regions]

definitions:
  # A grid axis is a number, a list of numbers, or "start:stop:step" (stop included when on the
  # grid). Each keyword applies to its own type only, so an error names the offending value.
  amplitude_axis:
    description: "A/L (dimensionless), 0 < A/L <= 0.3: a number, a list, or 'start:stop:step'"
    type: [number, array, string]
    exclusiveMinimum: 0
    maximum: 0.3
    minItems: 1
    items: {type: number, exclusiveMinimum: 0, maximum: 0.3}
    pattern: "^[0-9.eE+-]+:[0-9.eE+-]+:[0-9.eE+-]+$"
  period_axis:
    description: "T/T1 (dimensionless), 0 < T/T1 <= 10: a number, a list, or 'start:stop:step'"
    type: [number, array, string]
    exclusiveMinimum: 0
    maximum: 10
    minItems: 1
    items: {type: number, exclusiveMinimum: 0, maximum: 10}
    pattern: "^[0-9.eE+-]+:[0-9.eE+-]+:[0-9.eE+-]+$"

properties:
  name:
    description: campaign name; results go to results/<name>/
    type: string
    pattern: "^[A-Za-z0-9_-]+$"
  results:
    description: results folder (default results/<name>)
    type: string
  periods:
    description: simulated duration in forcing periods (regions may override)
    type: number
    exclusiveMinimum: 0
    maximum: 10000
    default: 100
  transient_periods:
    description: forcing periods skipped before the WEFD window (regions may override)
    type: number
    minimum: 0
    default: 80
  threads:
    description: threads per run job (campaign run --threads); 1 measured fastest on 2 cores
    type: integer
    minimum: 1
    maximum: 256
    default: 1
  mem_mb:
    description: memory request per run job (MB)
    type: integer
    minimum: 100
    default: 1000
  runtime:
    description: "wall-time request per run job (minutes; used by cluster executors); default: for SPH runs the run's cost estimate (campaign run --dry-run) x 1.5 + 10, otherwise 60"
    type: integer
    minimum: 1
  checkpoint_wall:
    description: wall-clock seconds between the checkpoints of a run (campaign run --checkpoint-wall)
    type: integer
    minimum: 1
    default: 300
  scene:
    description: the physical problem shared by every run
    type: object
    additionalProperties: false
    default: {}
    properties:
      fill_depth: {description: "still depth h (m)", type: number, exclusiveMinimum: 0, default: 0.35}
      tank_length: {description: "tank length L (m)", type: number, exclusiveMinimum: 0, default: 1.0}
      tank_height: {description: "tank height (m)", type: number, exclusiveMinimum: 0, default: 1.0}
      ramp_periods: {description: "start-up ramp of the sway (forcing periods)", type: number, minimum: 0, default: 0}
      gravity: {description: "gravity g (m/s^2)", type: number, exclusiveMinimum: 0, default: 9.81}
      probes:
        description: "probe distances from the left wall (m)"
        type: array
        minItems: 1
        items: {type: number, minimum: 0}
        default: [0.01, 0.05, 0.5, 0.95, 0.99]
  regions:
    description: parts of the (A/L, T/T1) grid, each run by one model
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [name, model, amplitude, period_ratio]
      properties:
        name: {description: region name (its WEFD table is wefd/<name>.nc), type: string, pattern: "^[A-Za-z0-9_]+$"}
        model: {description: "model of every run of the region (with fidelity auto: the most expensive one allowed)", enum: [linear, modal, sph]}
        fidelity:
          description: "fixed: every point runs the model; auto: each point runs the cheapest valid model up to it (campaign fidelity)"
          enum: [fixed, auto]
          default: fixed
        physics:
          description: "SPH terms of every run: reference (as the region's numerics say) or auto (LES and shifting follow each scene, campaign run --physics auto: the setting that keeps long records within the stability bounds, docs/stability.md); model sph, fidelity fixed, continuation none"
          enum: [reference, auto]
          default: reference
        amplitude: {$ref: "#/definitions/amplitude_axis"}
        period_ratio: {$ref: "#/definitions/period_axis"}
        continuation:
          description: "none: every point from rest; up, down or both: sweeps along continuation_axis, each point started from the previous one's final state (campaign run --start-from) and stopped adaptively, the first from rest (models modal and sph)"
          enum: [none, up, down, both]
          default: none
        continuation_axis:
          description: "the axis a continuation sweeps (one chain per value of the other axis)"
          enum: [period_ratio, amplitude]
          default: period_ratio
        periods: {description: "duration (forcing periods; default: the top-level periods)", type: number, exclusiveMinimum: 0, maximum: 10000}
        transient_periods: {description: "WEFD transient (forcing periods; default: the top-level transient_periods)", type: number, minimum: 0}
        resolution: {description: "SPH resolution N = h/dr (model sph only)", type: integer, minimum: 4, maximum: 1000}
        numerics:
          description: "model settings (keys of the model's settings class)"
          type: object
          default: {}
          properties:
            backend: {description: "model sph: where the solver runs, cpu or cuda (a GPU, the extra .[cuda]); the same run ids either way (docs/solver.md 15)", enum: [cpu, cuda]}
        mem_mb: {description: "memory per run job of this region (MB; default: the top-level mem_mb)", type: integer, minimum: 100}
        runtime: {description: "wall-time request per run job of this region (minutes; default: the top-level runtime)", type: integer, minimum: 1}
        threads: {description: "threads per run job of this region (default: the top-level threads)", type: integer, minimum: 1, maximum: 256}
  theory:
    description: theory curves drawn over the campaign (campaign theory)
    type: object
    additionalProperties: false
    default: {}
    properties:
      models:
        description: theory curves computed and drawn over the runs
        type: array
        items: {enum: [linear, duffing, modal]}
        default: [linear, duffing, modal]
      amplitude:
        $ref: "#/definitions/amplitude_axis"
        description: "A/L of the theory curves (default: every amplitude of the regions): a number, a list, or 'start:stop:step'"
      period_ratio:
        $ref: "#/definitions/period_axis"
        description: "the fine T/T1 grid of the theory curves: a number, a list, or 'start:stop:step'"
        default: "0.5:1.6:0.01"
      damping: {description: "modal damping ratio xi of the theory curves", type: number, minimum: 0, maximum: 0.5, default: 0.01}
      periods: {description: "modal theory: forcing periods integrated (default: the campaign's)", type: number, exclusiveMinimum: 0}
      transient_periods: {description: "modal theory: transient before the window (default: the campaign's)", type: number, minimum: 0}
  figures:
    description: what the report draws
    type: object
    additionalProperties: false
    default: {}
    properties:
      probe: {description: probe of the WEFD figures, type: string, default: eta5}
      cases:
        description: runs that get time series, spectra, phase maps (and an SPH snapshot)
        type: array
        default: []
        items:
          type: object
          additionalProperties: false
          required: [region, amplitude, period_ratio]
          properties:
            region: {description: "name of a region of this campaign", type: string}
            amplitude: {description: "A/L of the run (a grid value of the region)", type: number, exclusiveMinimum: 0, maximum: 0.3}
            period_ratio: {description: "T/T1 of the run (a grid value of the region)", type: number, exclusiveMinimum: 0, maximum: 10}
  stability:
    description: "the stability matrix (campaign.fidelity.stability, docs/stability.md): one SPH job per case and the table stability.csv|nc|html in the results folder; absent: not run"
    type: object
    additionalProperties: false
    properties:
      resolution: {description: "SPH resolution N = h/dr of every case that does not fix its own", type: integer, minimum: 4, maximum: 1000, default: 10}
      periods: {description: "forcing periods of every case that does not fix its own duration", type: number, exclusiveMinimum: 0, maximum: 10000, default: 8}
      cases:
        description: "'all' or a list of case names of campaign.fidelity.stability.CASES"
        type: [string, array]
        pattern: "^all$"
        minItems: 1
        items: {type: string}
        default: all
      max_wall: {description: "wall-clock seconds per case before it ends as 'not finished'", type: number, exclusiveMinimum: 0, default: 1800}
      threads: {description: "threads per case job", type: integer, minimum: 1, maximum: 256, default: 1}
      physics: {description: "the terms every case runs with: 'reference' (every term on) or 'auto' (LES and shifting follow the scene, as in a fidelity: auto campaign; campaign.fidelity.physics)", enum: [reference, auto], default: reference}
