"""campaign: sloshing parameter campaigns in swaying tanks.

How high does the free surface climb, and in which dynamical regime, for every sway amplitude A
and period T? The package holds the physics (``scene``), the models (``theory``, ``sph``), the
files (``io``), the reductions (``analysis``) and the command line (``cli``); see the README.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("campaign")
except PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0+unknown"

__all__ = ["__version__"]
