"""armctl: adaptive neural control of an uncertain 2-link manipulator.

Implements Zhao, Song & Ai (2025), "Adaptive Robust Control Schemes for an Uncertain 2-dof
Manipulator Subjected to Disturbances": the arm model, an RBF network, the backstepping
(sec. 3.1) and filtered-variable (sec. 3.2) adaptive controllers and the simulation study
(sec. 4), with the paper's errata corrected (docs/DESIGN.md).

* ``armctl_core`` — the compiled C++17 real-time core (import it directly for speed).
* ``armctl.reference`` — the independent NumPy reference implementation (the specification).
* ``armctl.simulate`` — one front end over both, returning a :class:`SimulationResult`.
"""

from armctl.simulation import CONTROLLERS, IMPLEMENTATIONS, SimulationResult, simulate

__version__ = "0.1.0"
__all__ = ["simulate", "SimulationResult", "CONTROLLERS", "IMPLEMENTATIONS", "__version__"]
