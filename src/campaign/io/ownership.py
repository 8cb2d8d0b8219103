"""Which campaign file owns a results folder: a campaign never writes into another one's folder.

A campaign's outputs go to ``results/<name>/`` (``campaign.config.campaign_file.results_folder``).
Two campaign files with the same ``name`` would otherwise share that folder, and the second
would overwrite the first one's run files, WEFD tables and report. The first campaign to use a
folder therefore records its campaign file there; any other file is refused.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Sequence

from campaign.errors import InputError
from campaign.io.atomic import write_atomic

__all__ = ["OWNER_FILE", "claim_results_folder"]

OWNER_FILE = "campaign-source.json"
"""File in a results folder naming the campaign file(s) that write there (JSON)."""


def claim_results_folder(results: str | os.PathLike, configfiles: Sequence[str | os.PathLike], *,
                         check_only: bool = False) -> None:
    """Make ``results`` the folder of the campaign read from ``configfiles``, or refuse.

    The first campaign that uses a folder records its campaign file(s) (absolute paths) in
    ``<results>/campaign-source.json``; a later campaign read from other files that names the same
    folder (the same ``name``, or the same ``results``) raises InputError instead of writing over
    the first one's outputs. Editing the campaign file itself keeps its folder. ``check_only``
    (a dry run) checks without writing the record.
    """
    sources = [str(Path(f).resolve()) for f in configfiles]
    owner = Path(results) / OWNER_FILE
    if owner.is_file():
        try:
            recorded = json.loads(owner.read_text(encoding="utf-8"))["configfiles"]
        except (OSError, ValueError, KeyError, TypeError):
            raise InputError(str(owner), "unreadable", "must be the JSON record of the campaign file that owns "
                             "the folder; delete it to let this campaign take the folder") from None
        if sorted(recorded) != sorted(sources):
            raise InputError("name", Path(results).name,
                             f"{results}/ holds the results of the campaign file {', '.join(recorded)}; give this "
                             "campaign its own name (or results folder), or delete that folder first")
        return
    if check_only:
        return
    Path(results).mkdir(parents=True, exist_ok=True)
    text = json.dumps({"configfiles": sources}, indent=1) + "\n"
    write_atomic(owner, lambda tmp: tmp.write_text(text, encoding="utf-8"))
