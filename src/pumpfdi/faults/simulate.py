"""One faulted simulation: drift the pump, simulate, apply the sensor faults.

The sequence every caller needs (``pumpfdi simulate --fault``, a signature-sweep case, a
notebook): pump faults drift the :class:`~pumpfdi.params.ParameterSet`
(:func:`~pumpfdi.faults.apply.apply_faults`), the drifted pump is simulated with the fault
records in the Run's metadata, and sensor faults then alter the measured channels
(:func:`~pumpfdi.faults.apply.apply_sensor_faults`, after the sensor-noise model so a biased
sensor is also noisy). Written once, here.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

from pumpfdi.errors import ConfigError
from pumpfdi.faults.apply import (
    FaultInstance,
    apply_faults,
    apply_sensor_faults,
    fault_records,
    parse_fault_args,
)
from pumpfdi.faults.spec import FaultSpec, load_faults

if TYPE_CHECKING:
    from pumpfdi.params import ParameterSet
    from pumpfdi.run import Run

FaultArg = FaultInstance | str | tuple[str | FaultSpec, float]


def resolve_faults(
    faults: Sequence[FaultArg], specs: Mapping[str, FaultSpec] | None = None
) -> list[FaultInstance]:
    """Fault instances from instances, ``"ID=SEVERITY"`` strings or ``(id or spec, severity)``.

    Parameters
    ----------
    faults : sequence
        Faults in the order they are applied.
    specs : mapping or None
        Known fault specs by id; default the shipped ``faults/`` folder (loaded only when an id
        must be resolved).

    Returns
    -------
    list of FaultInstance
        In the order given.

    Raises
    ------
    ConfigError
        Unknown id, malformed string, severity outside [0, 1].

    Examples
    --------
    >>> [(f.spec.id, f.severity) for f in resolve_faults([("bearing_degradation", 0.5)])]
    [('bearing_degradation', 0.5)]
    """
    out: list[FaultInstance] = []
    known = specs
    for f in faults:
        if isinstance(f, FaultInstance):
            out.append(f)
            continue
        if known is None and (isinstance(f, str) or not isinstance(f[0], FaultSpec)):
            known = load_faults()
        if isinstance(f, str):
            out.extend(parse_fault_args([f], known))
            continue
        ident, severity = f
        if isinstance(ident, FaultSpec):
            out.append(FaultInstance(ident, float(severity)))
            continue
        assert known is not None
        if ident not in known:
            raise ConfigError(f"fault {ident!r}: unknown fault (known: {', '.join(known)})")
        out.append(FaultInstance(known[ident], float(severity)))
    return out


def simulate_faulted(
    pump: ParameterSet | str,
    profile: Any = "constant",
    faults: Sequence[FaultArg] = (),
    *,
    fault_specs: Mapping[str, FaultSpec] | None = None,
    after_simulate: Callable[[Run, ParameterSet], Run] | None = None,
    **simulate_kwargs: Any,
) -> Run:
    """Simulate a pump with faults: drift, :func:`pumpfdi.simulate`, sensor faults.

    Parameters
    ----------
    pump : ParameterSet or str
        Nominal parameter set or built-in id.
    profile : Profile or str
        Profile (id, file or object).
    faults : sequence
        :class:`FaultInstance`, ``"ID=SEVERITY"`` strings or ``(id or FaultSpec, severity)``.
    fault_specs : mapping or None
        Fault specs to resolve ids against (default: the shipped ``faults/`` folder).
    after_simulate : callable or None
        ``(run, drifted_pump) -> run`` applied before the sensor faults, e.g. a higher layer's
        vibration model (``pumpfdi.vibro.add_vibration``), so that sensor faults act on
        everything that is measured.
    **simulate_kwargs
        Passed to :func:`pumpfdi.prototype.simulate` (not ``faults``).

    Returns
    -------
    Run
        The faulted run; ``meta["faults"]`` holds the fault records,
        ``meta["faulted_params_hash"]`` the hash of the drifted set.

    Examples
    --------
    >>> run = simulate_faulted("eha-mbd7", "constant", [("bearing_degradation", 1.0)],
    ...                        duration_s=0.002, sample_rate_hz=5000.0, sensors="ideal")
    >>> run.meta["faults"][0]["id"]
    'bearing_degradation'
    """
    from pumpfdi.params import load_pump
    from pumpfdi.prototype import simulate

    if "faults" in simulate_kwargs:
        raise ConfigError("simulate_faulted: pass faults as the third argument")
    nominal = load_pump(pump) if isinstance(pump, str) else pump
    instances = resolve_faults(faults, fault_specs)
    drifted = apply_faults(nominal, instances)
    run = simulate(drifted, profile, faults=fault_records(instances), **simulate_kwargs)
    run.meta["faulted_params_hash"] = drifted.params_hash
    if after_simulate is not None:
        run = after_simulate(run, drifted)
    return apply_sensor_faults(run, instances)
