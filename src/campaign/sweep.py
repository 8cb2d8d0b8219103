"""Resumable campaign sweeps: run the Snakemake workflow so that a killed campaign simply restarts.

After a SIGKILL Snakemake leaves its lock (``.snakemake/locks``) and incomplete markers
(``.snakemake/incomplete``) behind; the next plain ``snakemake`` refuses to start and asks for
``--unlock``. Unlocking blindly is unsafe: the other campaign might still be running. A sweep
therefore

1. takes an exclusive ``flock`` on ``.snakemake/campaign-sweep.lock`` in the working directory
   (released by the kernel when its holder dies, however it dies), so two sweeps never overlap;
2. looks for live processes of that campaign (a Snakemake working in the directory, or a
   ``campaign run`` job, perhaps orphaned by a killed Snakemake, writing a run file under the
   directory's ``runs`` folders) and refuses to go on while there are any, naming them;
3. only then removes a stale Snakemake lock (``snakemake --unlock``), and runs
   ``snakemake --rerun-incomplete --keep-going`` (rerun triggers: ``RERUN_TRIGGERS``): completed
   runs are kept, interrupted ones rerun and continue from their checkpoints (``campaign run``
   resumes by default);
4. builds the HTML report when asked.

Linux only for the process check (``/proc``); elsewhere it relies on the flock alone and says so.
"""

from __future__ import annotations

import contextlib
import fcntl
import logging
import os
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator, Sequence

from campaign.config.campaign_file import check_campaign_config, load_campaign_file, load_schema, results_folder
from campaign.errors import CampaignError, InputError
from campaign.io.ownership import claim_results_folder

__all__ = ["RERUN_TRIGGERS", "SweepBusy", "SweepOptions", "campaign_processes", "sweep_lock", "stale_snakemake_lock", "run_sweep"]

log = logging.getLogger(__name__)

LOCK_NAME = "campaign-sweep.lock"

RERUN_TRIGGERS = ("mtime", "params", "input", "software-env")
"""Snakemake's default triggers less ``code``: run ids already name every result-changing setting,
so editing a rule's command or a figure script must not re-run hours of simulations."""


class SweepBusy(CampaignError):
    """The campaign directory is in use by another sweep or a live Snakemake / campaign run."""


@dataclass(frozen=True)
class SweepOptions:
    """One sweep: the Snakefile, config file, working directory, cores, report and extra arguments."""

    snakefile: Path
    configfile: Path
    directory: Path
    cores: int = 2
    report: Path | None = None
    dry_run: bool = False
    extra: Sequence[str] = field(default_factory=tuple)


def _ancestors() -> set[int]:
    pids, pid = set(), os.getpid()
    while pid > 1:
        pids.add(pid)
        try:
            with open(f"/proc/{pid}/stat") as fh:
                pid = int(fh.read().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            break
    return pids


def _is_snakemake(argv: list[str]) -> bool:
    return any("snakemake" in os.path.basename(a) for a in argv)


def _run_output(argv: list[str]) -> str | None:
    """The --out of a ``campaign run`` command line (``campaign run`` or ``-m campaign run``), else None."""
    names = [os.path.basename(a) for a in argv]
    for i in range(len(names) - 1):
        if names[i] == "campaign" and names[i + 1] == "run" and "--out" in argv[i + 2:-1]:
            return argv[argv.index("--out", i + 2) + 1]
    return None


def campaign_processes(directory: Path) -> list[tuple[int, str]]:
    """Live processes (pid, command line) of a campaign in ``directory`` (never our own ancestors).

    A process counts when it is Snakemake working in ``directory``, or a ``campaign run`` job
    (orphaned by a killed Snakemake) writing a run file under ``directory`` in a ``runs`` folder
    of the workflow's layout; other ``campaign run`` commands started there do not.
    """
    directory = Path(directory).resolve()
    mine = _ancestors()
    found = []
    for entry in Path("/proc").iterdir() if Path("/proc/self").exists() else []:
        if not entry.name.isdigit() or int(entry.name) in mine:
            continue
        try:
            cwd = Path(os.readlink(entry / "cwd"))
            words = [a.decode(errors="replace") for a in (entry / "cmdline").read_bytes().split(b"\0") if a]
        except OSError:
            continue
        if not words:
            continue
        out = _run_output(words)
        if out is not None:
            target = (cwd / out).resolve()
            if target.is_relative_to(directory) and "runs" in target.relative_to(directory).parts:
                found.append((int(entry.name), " ".join(words)))
        elif cwd == directory and _is_snakemake(words):
            found.append((int(entry.name), " ".join(words)))
    return found


@contextlib.contextmanager
def sweep_lock(directory: Path) -> Iterator[Path]:
    """Hold the exclusive sweep lock of ``directory``; SweepBusy if another sweep holds it."""
    folder = Path(directory) / ".snakemake"
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / LOCK_NAME
    with open(path, "a+") as fh:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise SweepBusy(f"another campaign sweep is running in {directory} (it holds {path})") from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"{os.getpid()}\n")
        fh.flush()
        try:
            yield path
        finally:
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)


def stale_snakemake_lock(directory: Path) -> bool:
    """Whether Snakemake's own lock files exist in ``directory`` (stale once no campaign process lives)."""
    locks = Path(directory) / ".snakemake" / "locks"
    return locks.is_dir() and any(locks.iterdir())


def _snakemake(options: SweepOptions, *args: str) -> list[str]:
    return [sys.executable, "-m", "snakemake", "--snakefile", str(options.snakefile), "--configfile",
            str(options.configfile), "--directory", str(options.directory), *args]


def _check(options: SweepOptions) -> None:
    if not options.snakefile.is_file():
        raise InputError("--snakefile", str(options.snakefile), "no such file (run from the repository root or name it)")
    if not (isinstance(options.cores, int) and options.cores >= 1):
        raise InputError("--cores", options.cores, "must be an integer >= 1")
    config = load_campaign_file(options.configfile)
    check_campaign_config(config, load_schema(options.snakefile.parent / "config" / "schema.yaml"))
    claim_results_folder(options.directory / results_folder(config), [options.configfile], check_only=True)


def run_sweep(options: SweepOptions) -> int:
    """Run (or resume) the campaign of ``options``; return Snakemake's exit status.

    Raises SweepBusy when the campaign is running elsewhere (module docstring).
    """
    options = SweepOptions(**{**options.__dict__, "snakefile": Path(options.snakefile).resolve(),
                              "configfile": Path(options.configfile).resolve(),
                              "directory": Path(options.directory).resolve()})
    _check(options)
    options.directory.mkdir(parents=True, exist_ok=True)
    with sweep_lock(options.directory):
        if not Path("/proc/self").exists():
            log.warning("no /proc: cannot look for live Snakemake processes; relying on the sweep lock only")
        live = campaign_processes(options.directory)
        if live:
            listed = "; ".join(f"pid {pid}: {cmd[:120]}" for pid, cmd in live[:5])
            raise SweepBusy(f"the campaign in {options.directory} is still running ({listed}); "
                            "wait for it to finish or stop it before resuming")
        if stale_snakemake_lock(options.directory) and not options.dry_run:
            log.warning("removing the stale Snakemake lock of a killed campaign in %s", options.directory)
            subprocess.run(_snakemake(options, "--unlock"), check=True, stdout=subprocess.DEVNULL)
        args = ["--rerun-triggers", *RERUN_TRIGGERS, "--cores", str(options.cores), "--rerun-incomplete",
                "--keep-going", *options.extra]
        if options.dry_run:
            args.append("--dry-run")
        code = subprocess.call(_snakemake(options, *args))
        if code == 0 and options.report is not None and not options.dry_run:
            report = Path(options.report).resolve()
            code = subprocess.call(_snakemake(options, "--report", str(report)))
    return code
