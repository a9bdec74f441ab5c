"""The virtual prototype: the assembled piston-level EHA pump model in its circuit.

``003_d91e7a90c08e2f43.txt`` section II: a lumped-parameter, piston-level model of the pump in
its charge-accumulator circuit (state layout :mod:`.layout`, compiled right-hand side and
Jacobian :mod:`.rhs`, stiff integrator :mod:`.integrate`, parameter unpacking :mod:`.model`,
derivatives by named input fields :mod:`.sensitivity`,
test profiles :mod:`.profiles`, :func:`simulate` -> Run (sensor models from
:mod:`pumpfdi.analysis.sensors`), plots
:mod:`.plots`).
"""

from __future__ import annotations

from pumpfdi.prototype import _cache

# numba's cache of every compiled function of the package is keyed on all the sources it is
# built from (physics kernels included): installed before any of them is defined
_cache.install()

from pumpfdi.analysis.sensors import SensorSpec  # noqa: E402
from pumpfdi.prototype.conductances import LeakageConductances, leakage_conductances  # noqa: E402
from pumpfdi.prototype.loads import piston_thrust_loads, run_piston_thrust_loads  # noqa: E402
from pumpfdi.prototype.model import ActuatorSpec, ModelOptions, parameter_jacobian  # noqa: E402
from pumpfdi.prototype.profiles import Profile, builtin_profiles, load_profile  # noqa: E402
from pumpfdi.prototype.sensitivity import field_derivative, field_jacobian  # noqa: E402
from pumpfdi.prototype.simulate import SolverSettings, simulate  # noqa: E402

__all__ = [
    "ActuatorSpec",
    "LeakageConductances",
    "ModelOptions",
    "Profile",
    "SensorSpec",
    "SolverSettings",
    "builtin_profiles",
    "field_derivative",
    "field_jacobian",
    "leakage_conductances",
    "load_profile",
    "parameter_jacobian",
    "piston_thrust_loads",
    "run_piston_thrust_loads",
    "simulate",
]
