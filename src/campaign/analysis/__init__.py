"""Analysis of probe series: WEFD maxima and tables, spectra, phase maps, regime labels.

Imports neither ``campaign.sph`` nor ``campaign.theory``: SPH and theory are compared on equal
terms through their run files. Modules: ``window`` (post-transient window), ``maxima`` (spike
rule, maxima), ``wefd`` (one run), ``reduction`` (a campaign of run files with xarray + dask),
``spectra`` (spectra, phase maps, stroboscopic sections), ``regimes`` (labels), ``bounds`` (the
stated stability bounds of an SPH run, from its diagnostics).
"""
