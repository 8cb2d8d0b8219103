"""Every command the documentation shows works: the docs cannot drift from the CLI.

Commands are the lines of fenced ``console`` blocks that start with ``$ `` (and every line of
``sh``/``bash``/``shell`` blocks) in README.md, config/README.md and docs/*.md. A backslash at
the end of a line continues the command.

- A command whose trailing comment starts with ``long`` (``# long: about 70 s on two cores``) is
  too long for the test: it is only checked as far as its parser goes. ``campaign ...`` must be
  accepted by the campaign argument parser, ``snakemake ...`` may use only options Snakemake
  knows and must name files that exist, ``make X`` needs a target X in the Makefile,
  ``python SCRIPT ...`` must answer ``--help``, and ``pip install -e ".[EXTRA]"`` needs the extra
  in pyproject.toml.
- Every other command runs, in the order of its block, in a temporary folder that holds the
  repository's ``config/``, ``workflow/`` and ``Snakefile`` (so a block may use a file that an
  earlier command of the same block wrote), and must exit 0 within its time limit.
- ``<!-- docs-test: --periods=1 --snapshots=1.8 -->`` just before a block gives options their
  small values in the test: every command of the block that has such an option runs with that
  value instead (the reader sees the real command).
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from campaign.cli import build_parser

REPO = Path(__file__).resolve().parents[1]
PAGES = [REPO / "README.md", REPO / "config" / "README.md", *sorted((REPO / "docs").glob("*.md"))]
BLOCK = re.compile(r"(?:<!--\s*docs-test:(?P<small>[^>]*)-->\s*\n)?```(?P<lang>[A-Za-z]*)[^\n]*\n(?P<body>.*?)```", re.S)
SHELL_LANGS = {"sh", "bash", "shell"}
COMMAND_TIMEOUT = 240
"""Seconds one documented command may take in the test (the shortest SPH examples take about a minute)."""


@dataclass
class Command:
    page: str
    line: int
    text: str
    long: bool


@dataclass
class Block:
    page: str
    line: int
    commands: list[Command] = field(default_factory=list)
    small: dict[str, str] = field(default_factory=dict)

    @property
    def id(self) -> str:
        return f"{self.page}:{self.line}"


def _split_comment(text: str) -> tuple[str, str]:
    """(command, trailing comment) of one shell line; a # inside quotes is not a comment."""
    quote, i = None, 0
    while i < len(text):
        c = text[i]
        if quote:
            quote = None if c == quote else quote
        elif c in "'\"":
            quote = c
        elif c == "#" and (i == 0 or text[i - 1].isspace()):
            return text[:i].rstrip(), text[i + 1:].strip()
        i += 1
    return text.rstrip(), ""


def _blocks(page: Path) -> list[Block]:
    text = page.read_text(encoding="utf-8")
    name = str(page.relative_to(REPO))
    found = []
    for match in BLOCK.finditer(text):
        lang = match.group("lang").lower()
        if lang != "console" and lang not in SHELL_LANGS:
            continue
        start = text[:match.start("body")].count("\n") + 1
        block = Block(name, start)
        if match.group("small"):
            for option in match.group("small").split():
                key, _, value = option.partition("=")
                block.small[key] = value
        pending, first = "", 0
        for offset, raw in enumerate(match.group("body").splitlines()):
            line = raw.strip()
            if not pending:
                if lang == "console":
                    if not line.startswith("$ "):
                        continue
                    line = line[2:]
                elif not line or line.startswith("#"):
                    continue
                first = start + offset
            if line.endswith("\\"):
                pending += line[:-1] + " "
                continue
            command, comment = _split_comment(pending + line)
            pending = ""
            block.commands.append(Command(name, first, command, comment.lower().startswith("long")))
        if block.commands:
            found.append(block)
    return found


BLOCKS = [block for page in PAGES if page.exists() for block in _blocks(page)]


def _with_small_values(command: str, small: dict[str, str]) -> str:
    """``command`` with each option of ``small`` given its small value (``--periods 40`` or
    ``--periods=40`` becomes ``--periods 1``); the rest of the text, redirections included, as is."""
    for key, value in small.items():
        command = re.sub(rf"(?<!\S){re.escape(key)}(=|\s+)\S+", lambda m: f"{key}{m.group(1)}{value}", command)
    return command


def _bin() -> Path:
    return Path(sys.executable).parent


def _words(command: str) -> list[str]:
    """The command's words, leading environment assignments (``NUMBA_NUM_THREADS=1``) kept, the
    repository's ``.venv/bin/`` tools taken from the interpreter running the test."""
    words = shlex.split(command)
    if words and words[0].startswith(".venv/bin/"):
        words[0] = str(_bin() / words[0].removeprefix(".venv/bin/"))
    return words


def _check_campaign_parser(words: list[str]) -> None:
    argv = words[1:]
    parser = build_parser(next((w for w in argv if not w.startswith("-")), None))
    try:
        parser.parse_args(argv)
    except SystemExit as exc:
        raise AssertionError(f"campaign's parser refuses {' '.join(words)!r} (exit {exc.code})") from None


def _snakemake_help() -> str:
    return subprocess.run([str(_bin() / "snakemake"), "--help"], capture_output=True, text=True, timeout=120).stdout


def _check_long(command: str) -> None:
    words = [w for w in _words(command) if not re.fullmatch(r"[A-Z_][A-Z0-9_]*=\S*", w)]
    tool = Path(words[0]).name
    if tool == "campaign":
        _check_campaign_parser(words)
    elif tool == "snakemake":
        known = _snakemake_help()
        for i, word in enumerate(words):
            if word.startswith("--"):
                assert f"{word.split('=')[0]} " in known or f"{word.split('=')[0]}," in known, word
            if word in ("--configfile", "--profile", "--snakefile"):
                assert (REPO / words[i + 1]).exists(), words[i + 1]
    elif tool == "make":
        makefile = (REPO / "Makefile").read_text()
        for target in words[1:]:
            assert re.search(rf"^{re.escape(target)}:", makefile, re.M), f"no make target {target!r}"
    elif tool in ("python", "python3"):
        script = REPO / words[1]
        assert script.is_file(), words[1]
        done = subprocess.run([sys.executable, str(script), "--help"], capture_output=True, text=True, timeout=120,
                              cwd=REPO)
        assert done.returncode == 0, done.stderr[-2000:]
    elif tool == "pip" and words[1:3] == ["install", "-e"]:
        extras = re.fullmatch(r"\.\[(.+)\]", words[3])
        assert extras, words[3]
        declared = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["optional-dependencies"]
        for extra in extras.group(1).split(","):
            assert extra in declared, f"no extra {extra!r} in pyproject.toml"
    else:
        raise AssertionError(f"no check for a long {tool!r} command: run it in the test or teach the test its parser")


def _workdir(tmp_path: Path) -> Path:
    work = tmp_path / "work"
    work.mkdir()
    for name in ("config", "workflow", "Snakefile"):
        (work / name).symlink_to(REPO / name)
    return work


def test_the_pages_show_commands():
    pages = {block.page for block in BLOCKS}
    assert "README.md" in pages and "docs/commands.md" in pages and "docs/workflow.md" in pages
    assert sum(not c.long for b in BLOCKS for c in b.commands) >= 10


def test_the_parser_of_the_test_reads_markers():
    assert _split_comment('campaign sweep --configfile a.yaml   # long: about 70 s') == (
        "campaign sweep --configfile a.yaml", "long: about 70 s")
    assert _split_comment('pip install -e ".[a#b]"') == ('pip install -e ".[a#b]"', "")
    assert _with_small_values("run --periods 30 --x=3 > out", {"--periods": "1", "--x": "2"}) == (
        "run --periods 1 --x=2 > out")


@pytest.mark.parametrize("block", BLOCKS, ids=lambda b: b.id)
def test_documented_commands_work(block, tmp_path):
    work = _workdir(tmp_path)
    env = {**os.environ, "PATH": os.pathsep.join([str(_bin()), os.environ.get("PATH", "")]),
           "MPLBACKEND": "Agg"}
    for command in block.commands:
        where = f"{command.page}:{command.line}: {command.text}"
        if command.long:
            try:
                _check_long(command.text)
            except AssertionError as exc:
                raise AssertionError(f"{where}: {exc}") from None
            continue
        text = _with_small_values(command.text, block.small)
        if text.startswith(".venv/bin/"):
            text = f"{shlex.quote(str(_bin()))}/{text.removeprefix('.venv/bin/')}"
        done = subprocess.run(text, shell=True, cwd=work, env=env, capture_output=True, text=True,
                              timeout=COMMAND_TIMEOUT)
        assert done.returncode == 0, f"{where}: exit {done.returncode}\n{(done.stdout + done.stderr)[-3000:]}"
    shutil.rmtree(work, ignore_errors=True)


def test_the_readme_shows_config_example_as_it_is():
    """The campaign file the README walks through is config/example.yaml (comments aside)."""
    import yaml

    text = (REPO / "README.md").read_text(encoding="utf-8")
    shown = re.search(r"`config/example.yaml` is a complete campaign file.*?```yaml\n(.*?)```", text, re.S)
    assert shown, "the README's example campaign block is missing"
    assert yaml.safe_load(shown.group(1)) == yaml.safe_load((REPO / "config" / "example.yaml").read_text())
