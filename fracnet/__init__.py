"""fracnet: steady and transient flow on fracture networks (graphs with cubic-law edges)."""
from .laws import WATER, Fluid, cubic_law_conductance
from .network import Network
from .solve import FlowResult, solve
from .segments import segments_to_network, remove_dead_ends
from .generators import FractureSet, add_persistent_fracture, random_dfn, voronoi_joints

__all__ = ["Network", "Fluid", "WATER", "cubic_law_conductance", "FlowResult", "solve",
           "segments_to_network", "remove_dead_ends", "voronoi_joints",
           "FractureSet", "random_dfn", "add_persistent_fracture"]
