"""Sloshing theory for the swaying 2D tank (docs/theory.md).

- ``coefficients``: natural frequencies, forcing coefficients P_n, the nonlinear modal
  coefficients d1..d10 and the cubic (Duffing) coefficient m(sigma);
- ``linear``: natural periods and the linear forced response (steady, from rest, damped);
- ``modal``: time integration of the nonlinear multimodal equations (two forms);
- ``duffing``: steady secular branches, their stability, folds (jump periods), eta per branch;
- ``validity``: the validity flags of docs/theory.md section 6 and the form/m spread band;
- ``damping``: laminar boundary-layer and bulk viscous estimates of the modal damping ratio.

Never imports ``campaign.sph``, ``io`` or anything above it.
"""

from campaign.theory.coefficients import critical_depth_ratio

__all__ = ["critical_depth_ratio"]
