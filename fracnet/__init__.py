"""fracnet: steady and transient flow on fracture networks (graphs with cubic-law edges).

SI units throughout.  The public API is what ``__all__`` lists; the submodules
``aperture``, ``upscale``, ``transient``, ``trace`` (flow along one rough fracture),
``aperture_map`` (flow through a fracture's aperture map), ``io``, ``gallery`` and ``amg``
hold the rest.
"""

from .numpy_start import defer_for_the_command_line

# Before anything imports scipy: under fracnet's command line (python -m fracnet, the
# fracnet program) numpy's f2py and testing load when first used rather than at scipy's
# import (0.13-0.3 CPU s of every command; fracnet.numpy_start).  A user's program that
# imports fracnet keeps numpy's modules as they are.
defer_for_the_command_line()

from . import aperture, aperture_map, gallery, io, trace, transient, upscale  # noqa: F401  (fracnet.gallery etc.)
from .generators import FractureSet, add_persistent_fracture, random_dfn, voronoi_joints
from .laws import WATER, Fluid, cubic_law_conductance
from .network import Network
from .segments import remove_dead_ends, segments_to_network
from .solve import FlowAccuracyWarning, FlowResult, NoFlowError, solve
from .transient import TransientFlow
from .upscale import directional_permeability, permeability_tensor

__all__ = [
    "Network",
    "Fluid",
    "WATER",
    "cubic_law_conductance",
    "solve",
    "FlowResult",
    "NoFlowError",
    "FlowAccuracyWarning",
    "TransientFlow",
    "voronoi_joints",
    "random_dfn",
    "FractureSet",
    "add_persistent_fracture",
    "segments_to_network",
    "remove_dead_ends",
    "directional_permeability",
    "permeability_tensor",
]
