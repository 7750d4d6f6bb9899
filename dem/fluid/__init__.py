"""dem.fluid: fluid in the pores of a disc assembly, solved on ``fracnet``.

* :mod:`~dem.fluid.domains` — the pore network: domains (faces of the contact graph)
  and pipes (contacts), as a :class:`fracnet.Network`;
* :mod:`~dem.fluid.coupling` — pressure in time (implicit on fracnet, or PFC2D's explicit
  scheme), the fluid ledger, pressure forces on the discs;
* :mod:`~dem.fluid.injection` — injection into a borehole and hydraulic fracturing
  (paper 2);
* :mod:`~dem.fluid.hollow` — a hollow cylinder failed by external fluid pressure that
  flows through it into the empty cavity (paper 4).
"""

from .domains import PipeAperture, PoreNetwork, pore_network

__all__ = ["PipeAperture", "PoreNetwork", "pore_network"]
