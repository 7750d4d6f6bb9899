"""dem.fluid: fluid in the pores of a disc assembly, solved on ``fracnet``.

* :mod:`~dem.fluid.domains` — the pore network: domains (faces of the contact graph)
  and pipes (contacts), as a :class:`fracnet.Network`;
* :mod:`~dem.fluid.coupling` — pressure in time (implicit on fracnet, or PFC2D's explicit
  scheme), the fluid ledger, pressure forces on the discs;
* :mod:`~dem.fluid.kernels` — the compiled undrained update and pressure forces;
* :mod:`~dem.fluid.verification` — checks against theory (uniform pressure, steady and
  transient flow, the ledger, a pressurised hole).

The tests that use it — injection and hydraulic fracturing (paper 2), the hollow
cylinder under external fluid pressure (paper 4) — are in :mod:`dem.lab`.
"""

from .domains import PipeAperture, PoreNetwork, pore_network

__all__ = ["PipeAperture", "PoreNetwork", "pore_network"]
