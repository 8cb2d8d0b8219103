"""Figures (matplotlib only here): WEFD with theory overlays, signals and spectra, phase maps,
particle snapshots. No computation that ``campaign.analysis`` owns: the figures draw what the
analysis returns. Each module is imported on its own (``campaign.figures.wefd`` ...), so a command
that draws one kind of figure does not import the others.
"""

__all__: list[str] = []
