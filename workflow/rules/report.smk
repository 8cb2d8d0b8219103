# Figures and the HTML report (snakemake --report report.html): WEFD per amplitude with theory
# overlays, the chosen cases' signals, spectra, phase maps and SPH particle snapshots, and a
# summary page (what was run, how long each rule took, which runs failed and why).

from campaign.errors import InputError


def _case_specs():
    """The runs named under figures.cases (InputError if a case is not a grid point)."""
    chosen = []
    for index, case in enumerate(config["figures"]["cases"]):
        amplitude, ratio = format_value(case["amplitude"]), format_value(case["period_ratio"])
        found = [s for s in SPECS if (s.region, s.amplitude, s.period_ratio) == (case["region"], amplitude, ratio)]
        if not found:
            points = sorted({(s.amplitude, s.period_ratio) for s in SPECS if s.region == case["region"]})
            raise InputError(
                f"figures.cases[{index}]", dict(case),
                f"no run of region {case['region']!r} at A/L = {amplitude}, T/T1 = {ratio}; "
                f"the region's points are {', '.join(f'({a}, {t})' for a, t in points[:12]) or 'none'}",
            )
        chosen.append(found[0])
    return chosen


CASES = {spec.run_id: spec for spec in _case_specs()}
WEFD_TABLES = [f"{RESULTS}/wefd/{name}.nc" for name in REGIONS]
THEORY_TABLES = [f"{RESULTS}/theory/{name}.nc" for name in THEORY_MODELS]
FIGURE_FILES = (
    [f"{RESULTS}/figures/wefd-A{a}.png" for a in FIGURE_AMPLITUDES]
    + [f"{RESULTS}/figures/signals-{i}.png" for i in CASES]
    + [f"{RESULTS}/figures/phase-{i}.png" for i in CASES]
    + [f"{RESULTS}/figures/snapshot-{i}.png" for i, s in CASES.items() if s.model == "sph"]
)
REPORT_FILES = FIGURE_FILES + [f"{RESULTS}/summary.html"]


def _scene_params():
    scene = config["scene"]
    return {k: scene[k] for k in ("fill_depth", "tank_length", "gravity")}


def _case_run(wildcards):
    return f"{RESULTS}/{CASES[wildcards.run_id].path}"


def _case_transient(wildcards):
    region = REGIONS[CASES[wildcards.run_id].region]
    return float(region.get("transient_periods", config["transient_periods"]))


STATUS_FILES = {name: [f"{RESULTS}/{s.path[:-3]}.status.json" for s in SPECS if s.region == name] for name in REGIONS}


rule wefd_figure:
    input:
        tables=WEFD_TABLES,
        theory=THEORY_TABLES,
        status=[path for paths in STATUS_FILES.values() for path in paths],
    output:
        report(
            f"{RESULTS}/figures/wefd-A{{amplitude}}.png",
            caption="../report/wefd.rst",
            category="WEFD",
            labels={"A/L": "{amplitude}", "probe": config["figures"]["probe"]},
        ),
    log:
        f"{RESULTS}/logs/figures/wefd-A{{amplitude}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/wefd-A{{amplitude}}.tsv"
    params:
        amplitude=lambda w: float(w.amplitude),
        probe=config["figures"]["probe"],
        scene=_scene_params(),
        status=STATUS_FILES,
        dpi=120,
    script:
        "../scripts/wefd_figure.py"


use rule wefd_figure as readme_figure with:
    output:
        f"{RESULTS}/figures/readme-wefd-A{{amplitude}}.png",
    log:
        f"{RESULTS}/logs/figures/readme-wefd-A{{amplitude}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/readme-wefd-A{{amplitude}}.tsv"
    params:
        amplitude=lambda w: float(w.amplitude),
        probe=config["figures"]["probe"],
        scene=_scene_params(),
        status=STATUS_FILES,
        dpi=60,


rule signals_figure:
    input:
        _case_run,
    output:
        signals=report(
            f"{RESULTS}/figures/signals-{{run_id}}.png",
            caption="../report/signals.rst",
            category="Cases",
            subcategory="{run_id}",
            labels={"run": "{run_id}", "figure": "signals and spectra"},
        ),
        phase=report(
            f"{RESULTS}/figures/phase-{{run_id}}.png",
            caption="../report/phase.rst",
            category="Cases",
            subcategory="{run_id}",
            labels={"run": "{run_id}", "figure": "phase map"},
        ),
    log:
        f"{RESULTS}/logs/figures/signals-{{run_id}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/signals-{{run_id}}.tsv"
    params:
        probe=config["figures"]["probe"],
        transient=_case_transient,
    script:
        "../scripts/signals_figure.py"


rule snapshot_figure:
    input:
        _case_run,
    output:
        report(
            f"{RESULTS}/figures/snapshot-{{run_id}}.png",
            caption="../report/snapshot.rst",
            category="Cases",
            subcategory="{run_id}",
            labels={"run": "{run_id}", "figure": "particles"},
        ),
    log:
        f"{RESULTS}/logs/figures/snapshot-{{run_id}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures/snapshot-{{run_id}}.tsv"
    script:
        "../scripts/snapshot_figure.py"


rule summary:
    input:
        status=[path for paths in STATUS_FILES.values() for path in paths],
        tables=WEFD_TABLES,
        theory=THEORY_TABLES,
        # the figures too: the page's wall time per rule then covers every job of the campaign,
        # whatever order the jobs ran in (on a cluster the figures often finish first)
        figures=FIGURE_FILES,
    output:
        report(f"{RESULTS}/summary.html", caption="../report/summary.rst", category="Summary"),
    log:
        f"{RESULTS}/logs/summary.log",
    params:
        benchmarks=f"{RESULTS}/benchmarks",
        name=config["name"],
        regions=config["regions"],
    script:
        "../scripts/summary.py"
