"""The virtual prototype: the assembled piston-level EHA pump model in its circuit.

``003_d91e7a90c08e2f43.txt`` section II: a lumped-parameter, piston-level model of the pump in
its charge-accumulator circuit (state layout :mod:`.layout`, compiled right-hand side and
Jacobian :mod:`.rhs`, stiff integrator :mod:`.integrate`, parameter unpacking :mod:`.model`,
test profiles :mod:`.profiles`, :func:`simulate` -> Run (sensor models from
:mod:`pumpfdi.analysis.sensors`), plots
:mod:`.plots`).
"""

from __future__ import annotations

from pumpfdi.analysis.sensors import SensorSpec
from pumpfdi.prototype.conductances import LeakageConductances, leakage_conductances
from pumpfdi.prototype.model import ActuatorSpec, ModelOptions
from pumpfdi.prototype.profiles import Profile, builtin_profiles, load_profile
from pumpfdi.prototype.simulate import SolverSettings, simulate

__all__ = [
    "ActuatorSpec",
    "LeakageConductances",
    "ModelOptions",
    "Profile",
    "SensorSpec",
    "SolverSettings",
    "builtin_profiles",
    "leakage_conductances",
    "load_profile",
    "simulate",
]
