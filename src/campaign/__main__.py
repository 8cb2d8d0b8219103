"""``python -m campaign``: the same entry point as the ``campaign`` console script."""

from campaign.cli import main

raise SystemExit(main())
