"""fem_check: scikit-fem continuum references that the network and DEM results are judged against.

* :func:`lame_study` — thick-walled cylinder, plane strain, P1/P2 refinement study;
* :func:`kirsch_breakdown` — plate with a hole, hoop stress and Hubbert-Willis breakdown;
* :func:`stokes_channel` — Taylor-Hood Stokes flow against the (local) cubic law;
* :func:`radial_darcy` — radial Darcy flow in an annulus.

SI units; stress tensors tension positive, rock-mechanics loads compression positive.
"""

from .darcy import radial_darcy
from .kirsch import hubbert_willis, kirsch_breakdown, kirsch_hoop_stress
from .lame import lame_displacement, lame_stresses, lame_study
from .stokes import local_cubic_law, stokes_channel

__all__ = [
    "lame_study", "lame_stresses", "lame_displacement",
    "kirsch_breakdown", "kirsch_hoop_stress", "hubbert_willis",
    "stokes_channel", "local_cubic_law",
    "radial_darcy",
]
