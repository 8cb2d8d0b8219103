"""Draw the documentation's figures and tables from the study tables in docs/studies/*.csv.

The CSV files hold the measured numbers, one row per measurement, with where each came from
(columns ``commit``, ``date``, ``machine``, ``command``). This script

* draws docs/figures/*.png from them (matplotlib, Agg backend): eta5 against N per convergence
  scene with theory where it applies, the cost of SPH against N, mode 1's damping against N,
  the energy budget of the 300 s runs, and the fidelity savings;
* rewrites every Markdown table of docs/accuracy.md, docs/stability.md and docs/fidelity.md that
  sits between a marker pair

      <!-- table convergence.csv columns=scene,resolution,eta5 where="configuration=reference" -->
      <!-- /table -->

  with the rows of that CSV (``where``: ``column=value`` conditions joined by ``;``, a value may
  list alternatives joined by ``|``; ``columns``: which columns, in order; ``sort``: a column).

``--check`` rewrites nothing and exits 1 when a page's table differs from its CSV (the test
suite runs it). ``--figures DIR`` draws into DIR instead of docs/figures.

    python studies/docs_figures.py [--figures DIR] [--docs DIR] [--check]
    make docs-figures
"""

from __future__ import annotations

import argparse
import csv
import re
import shlex
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PAGES = ("accuracy.md", "stability.md", "fidelity.md")
MARKER = re.compile(r"<!-- table (?P<spec>.*?) -->\n(?P<body>.*?)<!-- /table -->\n", re.S)
LAMINAR_XI = 0.00038  # mode 1's laminar boundary-layer damping of the 1 m tank (campaign.theory.damping)
SCENES = ("A/L 0.01, T/T1 0.55", "A/L 0.01, T/T1 1.044", "A/L 0.01, T/T1 1.5", "A/L 0.03, T/T1 0.867")


def read_csv(studies: Path, name: str) -> list[dict[str, str]]:
    with (studies / name).open(newline="") as f:
        return list(csv.DictReader(f))


def _matches(row: dict[str, str], where: str) -> bool:
    for cond in filter(None, (c.strip() for c in where.split(";"))):
        column, _, values = cond.partition("=")
        if row[column.strip()] not in values.split("|"):
            return False
    return True


def render_table(studies: Path, spec: str) -> str:
    """The Markdown table a marker's spec asks for (header, rule, rows; trailing newline)."""
    words = shlex.split(spec)
    name, opts = words[0], dict(w.split("=", 1) for w in words[1:])
    rows = read_csv(studies, name)
    columns = opts["columns"].split(",") if "columns" in opts else list(rows[0])
    for c in columns:
        if c not in rows[0]:
            raise KeyError(f"{name} has no column {c!r}")
    rows = [r for r in rows if _matches(r, opts.get("where", ""))]
    if not rows:
        raise ValueError(f"no row of {name} matches {opts.get('where')!r}")
    if "sort" in opts:
        rows.sort(key=lambda r: r[opts["sort"]])
    cell = lambda v: v.replace("|", "\\|")  # noqa: E731
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(cell(r[c]) for c in columns) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def update_page(text: str, studies: Path) -> str:
    return MARKER.sub(lambda m: f"<!-- table {m['spec']} -->\n{render_table(studies, m['spec'])}<!-- /table -->\n",
                      text)


# ---------------------------------------------------------------- figures

def _num(v: str) -> float | None:
    v = v.replace(",", "").strip()
    try:
        return float(v)
    except ValueError:
        return None


def fig_convergence(plt, studies: Path, out: Path) -> Path:
    conv = read_csv(studies, "convergence.csv")
    orders = read_csv(studies, "convergence_orders.csv")
    n80 = read_csv(studies, "n80_window.csv")
    styles = {"reference": ("k", "o"), "flow": ("tab:blue", "s"), "flowmass": ("tab:cyan", "D"),
              "noshift": ("tab:orange", "v"), "quiet": ("tab:green", "^"), "lesfs": ("tab:purple", "x")}
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    for ax, scene in zip(axes.flat, SCENES):
        rows = [r for r in conv if r["scene"] == scene]
        for config, (colour, marker) in styles.items():
            pts = sorted((int(r["resolution"]), _num(r["eta5"])) for r in rows
                         if r["configuration"] == config and r["resolution"] and _num(r["eta5"]) is not None)
            if pts:
                ax.plot(*zip(*pts), color=colour, marker=marker, label=config)
        if scene == SCENES[0]:
            pts = [(int(r["resolution"]), float(r["eta5"])) for r in n80]
            ax.plot(*zip(*pts), color="0.5", marker="o", ls="--", label="reference, periods 8-14")
        for r in rows:
            if r["configuration"] in ("modal", "linear") and _num(r["eta5"]) is not None:
                ls = ":" if r["configuration"] == "modal" else "-."
                ax.axhline(float(r["eta5"]), color="tab:red", ls=ls, lw=1, label=r["numerics"])
        for r in orders:
            if r["scene"] == scene and r["series"] == "reference N = 10, 20, 40" and r["richardson_eta5"]:
                value = float(r["richardson_eta5"])
                if value < 2 * max(_num(x["eta5"]) or 0 for x in rows):
                    ax.axhline(value, color="k", ls="--", lw=0.8, label="reference, Richardson N = 10, 20, 40")
                else:
                    ax.annotate(f"Richardson value {value} (off scale)", (0.02, 0.95), xycoords="axes fraction",
                                fontsize=8, va="top")
        ax.set_xscale("log", base=2)
        ax.set_xticks([10, 20, 40, 80], ["10", "20", "40", "80"])
        ax.set_xlabel("N (particles per fill depth)")
        ax.set_ylabel("eta5, mean of the maxima (m)")
        ax.set_title(scene + " (periods 8-16 of 16)", fontsize=10)
        ax.legend(fontsize=6.5)
    fig.suptitle("config/convergence.yaml: eta5 against resolution")
    fig.tight_layout()
    return _save(fig, out / "convergence_eta5.png")


def fig_cost(plt, studies: Path, out: Path) -> Path:
    conv = read_csv(studies, "convergence.csv")
    costs = read_csv(studies, "costs.csv")
    damping = read_csv(studies, "mode_damping.csv")
    fig, ax = plt.subplots(figsize=(7, 5))
    for scene, marker in zip(SCENES, "os^D"):
        pts = sorted((int(r["resolution"]), float(r["cpu_s_per_sim_s"])) for r in conv
                     if r["scene"] == scene and r["configuration"] == "reference" and r["resolution"] != "80"
                     and r["cpu_s_per_sim_s"])
        ax.plot(*zip(*pts), marker=marker, label=f"study job, CPU s ({scene})")
    pts = sorted((int(r["resolution"]), float(r["cpu_s_per_sim_s"])) for r in damping
                 if r["amplitude_m"] == "0.01" and r["terms"] == "reference" and r["cpu_s_per_sim_s"])
    ax.plot(*zip(*pts), marker="x", ls=":", label="free decay a = 0.01 m, CPU s")
    for threads, marker in (("1", "P"), ("2", "*")):
        pts = sorted((int(r["resolution"]), _num(r["wall_s_per_sim_s"])) for r in costs
                     if r["source"].startswith("sph_throughput") and r["threads"] == threads)
        ax.plot(*zip(*pts), marker=marker, ls="--", label=f"sph_throughput at rest, wall s, {threads} thread(s)")
    for r in costs:
        if r["source"].startswith("campaign run"):
            ax.plot([int(r["resolution"])], [float(r["cpu_s_per_sim_s"])], "k*", ms=10,
                    label="default campaign SPH point, CPU s")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xticks([10, 20, 40, 80, 160], ["10", "20", "40", "80", "160"])
    ax.set_xlabel("N (particles per fill depth)")
    ax.set_ylabel("seconds per simulated second")
    ax.set_title("Cost of the reference SPH preset per resolution", fontsize=10)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, out / "cost_per_resolution.png")


def fig_damping(plt, studies: Path, out: Path) -> Path:
    rows = read_csv(studies, "mode_damping.csv")
    fig, ax = plt.subplots(figsize=(7, 5))
    series = {}
    for r in rows:
        if not r["xi1"] or r["numerics"] not in ("", "sound_speed 20 (preset)"):
            continue
        if r["terms"] not in ("reference", "quiet"):
            continue
        series.setdefault((r["terms"], r["amplitude_m"]), {})[int(r["resolution"])] = float(r["xi1"])
    for (terms, a), pts in sorted(series.items(), key=lambda kv: (kv[0][0], float(kv[0][1]))):
        ls = "-" if terms == "reference" else "--"
        ax.plot(sorted(pts), [pts[n] for n in sorted(pts)], marker="o", ls=ls, label=f"{terms}, a = {a} m")
    ax.axhline(LAMINAR_XI, color="k", ls=":", label="laminar boundary layers, 0.00038")
    ax.axhline(0.01, color="tab:red", ls=":", label="modal runs' default, 0.01")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xticks([10, 20, 40], ["10", "20", "40"])
    ax.set_xlabel("N (particles per fill depth)")
    ax.set_ylabel("mode-1 damping ratio xi1 (free decay)")
    ax.set_title("studies/mode_damping.py: numerical damping of mode 1", fontsize=10)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, out / "mode_damping.png")


def fig_long_runs(plt, studies: Path, out: Path) -> Path:
    rows = [r for r in read_csv(studies, "long_runs.csv") if r["resolution"] == "10"]
    colours = {"stable": "tab:green", "violated": "tab:red", "stopped": "tab:orange"}
    fig, ax = plt.subplots(figsize=(9, 0.32 * len(rows) + 1.5))
    labels = [f"{r['case']}: {r['numerics']}" for r in rows]
    values = [float(r["energy_budget"]) for r in rows]
    ax.barh(range(len(rows)), values, color=[colours[r["outcome"]] for r in rows])
    for i, r in enumerate(rows):
        if r["outcome"] == "violated" and r["mass_deviation"] and float(r["mass_deviation"]) > 0.5:
            ax.annotate(f"mass {r['mass_deviation']}", (values[i], i), fontsize=7, va="center",
                        xytext=(4, 0), textcoords="offset points")
    ax.axvline(0.05, color="k", ls="--", lw=1, label="energy bound +0.05")
    ax.set_yticks(range(len(rows)), labels, fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("energy budget over 300 s / energy scale (green: stable, red: violated)")
    ax.set_title("300 s runs at N = 10", fontsize=10)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, out / "long_runs.png")


def fig_fidelity(plt, studies: Path, out: Path) -> Path:
    auto = [r for r in read_csv(studies, "fidelity_auto.csv") if r["speedup"]]
    stops = [r for r in read_csv(studies, "adaptive_stop.csv") if r["model"] == "modal" and r["amplitude"]]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    for i, r in enumerate(auto):
        a1.bar([2 * i - 0.35, 2 * i + 0.35], [1.0, float(r["cost_auto"]) / float(r["cost_reference"])], width=0.6,
               color=["0.6", "tab:blue"])
        a1.annotate(f"{r['cost_reference']} / {r['cost_auto']} {r['cost_unit']}", (2 * i, 1.02), ha="center",
                    fontsize=7)
    a1.set_xticks([2 * i for i in range(len(auto))], [f"{r['points']} points, ceiling {r['ceiling']}" for r in auto],
                  fontsize=8)
    a1.set_ylabel("cost, all-SPH = 1 (grey), fidelity: auto (blue)")
    a1.set_ylim(0, 1.15)
    a1.set_title("fidelity: auto against all-SPH", fontsize=10)
    a2.bar(range(len(stops)), [float(r["stop_periods"]) for r in stops], color="tab:blue")
    a2.axhline(100, color="k", ls="--", lw=1, label="standard run, 100 periods")
    a2.axhline(300, color="tab:red", ls=":", lw=1, label="maximum, 300 periods")
    a2.set_xticks(range(len(stops)), [f"{r['amplitude']}, {r['period_ratio']}" for r in stops], fontsize=8)
    a2.set_xlabel("scene (A/L, T/T1)")
    a2.set_ylabel("forcing periods until --adaptive-stop")
    a2.set_title("Adaptive stop on the modal model", fontsize=10)
    a2.legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, out / "fidelity_savings.png")


def _save(fig, path: Path) -> Path:
    fig.savefig(path, dpi=80)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


FIGURES = (fig_convergence, fig_cost, fig_damping, fig_long_runs, fig_fidelity)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--figures", type=Path, default=REPO / "docs" / "figures", help="where the PNG files go")
    p.add_argument("--docs", type=Path, default=REPO / "docs", help="the folder of the pages and of studies/")
    p.add_argument("--check", action="store_true", help="do not rewrite the pages; exit 1 where a table differs")
    args = p.parse_args(argv)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    studies = args.docs / "studies"
    args.figures.mkdir(parents=True, exist_ok=True)
    for draw in FIGURES:
        print(f"figure {draw(plt, studies, args.figures)}")
    stale = []
    for page in PAGES:
        path = args.docs / page
        text = path.read_text()
        new = update_page(text, studies)
        if new != text:
            stale.append(page)
            if not args.check:
                path.write_text(new)
        print(f"{'stale' if new != text else 'up to date'}: {path.name} ({len(MARKER.findall(text))} tables)")
    if args.check and stale:
        print(f"tables differ from docs/studies/*.csv in {', '.join(stale)}: run make docs-figures", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
