"""Smooth (C-infinity) replacements for abs, sign, max, min, clip and step.

The prototype integrates stiff ODEs with implicit solvers, so every physics kernel must have a
finite, continuous Jacobian (docs/physics_api.md). These helpers replace the kinks of
``abs``/``sign``/``max``/``min``/``clip`` by hyperbolic forms with an explicit regularisation
width ``eps`` (same unit as ``x``; the exact function is recovered as ``eps -> 0``).

Every helper is decorated with :func:`jitable` (numba's ``register_jitable``): it stays an
ordinary Python/NumPy function (works on floats and broadcasting arrays) *and* can be called from
kernels compiled with ``numba.njit``. Kernels of other modules that call one another must use the
same decorator, otherwise numba cannot resolve the call in nopython mode.

Error bounds (all exact algebra): ``|smooth_abs(x, eps) - |x|| <= eps``;
``|smooth_max(a, b, eps) - max(a, b)| <= eps / 2``; ``|smooth_sign(x, eps)| < 1``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np
from numba.core.extending import register_jitable

F = TypeVar("F", bound=Callable[..., Any])

__all__ = [
    "jitable",
    "smooth_abs",
    "smooth_clip",
    "smooth_max",
    "smooth_min",
    "smooth_positive",
    "smooth_positive_slope",
    "smooth_sign",
    "smooth_step",
]


def jitable(func: F) -> F:
    """Register ``func`` so numba-compiled kernels can call it; return it unchanged.

    Parameters
    ----------
    func : callable
        A kernel written with NumPy ufuncs only (see docs/physics_api.md).

    Returns
    -------
    callable
        The same function object.
    """
    register_jitable(func)  # registers an overload; numba returns func itself
    return func


@jitable
def smooth_abs(x: Any, eps: Any) -> Any:
    """Smooth absolute value ``sqrt(x^2 + eps^2)``.

    Parameters
    ----------
    x : float or ndarray
        Argument. [any unit]
    eps : float or ndarray
        Regularisation width, > 0; the value at ``x = 0``. [unit of x]

    Returns
    -------
    float or ndarray
        ``sqrt(x^2 + eps^2)``, within ``eps`` of ``|x|``. [unit of x]

    Examples
    --------
    >>> round(float(smooth_abs(-3.0, 4.0)), 12)
    5.0
    """
    return np.sqrt(x * x + eps * eps)


@jitable
def smooth_sign(x: Any, eps: Any) -> Any:
    """Smooth sign ``x / sqrt(x^2 + eps^2)``, odd, slope ``1/eps`` at 0.

    Parameters
    ----------
    x : float or ndarray
        Argument. [any unit]
    eps : float or ndarray
        Regularisation width, > 0. [unit of x]

    Returns
    -------
    float or ndarray
        Value in (-1, 1). [-]

    Examples
    --------
    >>> float(smooth_sign(0.0, 1.0))
    0.0
    """
    return x / np.sqrt(x * x + eps * eps)


@jitable
def smooth_max(a: Any, b: Any, eps: Any) -> Any:
    """Smooth maximum ``(a + b + sqrt((a - b)^2 + eps^2)) / 2``.

    Parameters
    ----------
    a, b : float or ndarray
        Arguments. [any unit]
    eps : float or ndarray
        Regularisation width, > 0. [unit of a]

    Returns
    -------
    float or ndarray
        Smooth ``max(a, b)``, never below it, at most ``eps/2`` above. [unit of a]

    Examples
    --------
    >>> round(float(smooth_max(1.0, 5.0, 1e-9)), 9)
    5.0
    """
    return 0.5 * (a + b + np.sqrt((a - b) * (a - b) + eps * eps))


@jitable
def smooth_min(a: Any, b: Any, eps: Any) -> Any:
    """Smooth minimum ``(a + b - sqrt((a - b)^2 + eps^2)) / 2``.

    Parameters
    ----------
    a, b : float or ndarray
        Arguments. [any unit]
    eps : float or ndarray
        Regularisation width, > 0. [unit of a]

    Returns
    -------
    float or ndarray
        Smooth ``min(a, b)``, never above it, at most ``eps/2`` below. [unit of a]

    Examples
    --------
    >>> round(float(smooth_min(1.0, 5.0, 1e-9)), 9)
    1.0
    """
    return 0.5 * (a + b - np.sqrt((a - b) * (a - b) + eps * eps))


@jitable
def smooth_positive(x: Any, eps: Any) -> Any:
    """Smooth ramp ``max(x, 0)`` = ``smooth_max(x, 0, eps)``.

    Parameters
    ----------
    x : float or ndarray
        Argument. [any unit]
    eps : float or ndarray
        Regularisation width, > 0. [unit of x]

    Returns
    -------
    float or ndarray
        Positive value, ``eps/2`` at ``x = 0``. [unit of x]

    Examples
    --------
    >>> float(smooth_positive(0.0, 2.0))
    1.0
    """
    return 0.5 * (x + np.sqrt(x * x + eps * eps))


@jitable
def smooth_positive_slope(x: Any, eps: Any) -> Any:
    """Derivative of :func:`smooth_positive`, ``(1 + x / sqrt(x^2 + eps^2)) / 2``.

    Parameters
    ----------
    x : float or ndarray
        Argument. [any unit]
    eps : float or ndarray
        Regularisation width, > 0. [unit of x]

    Returns
    -------
    float or ndarray
        Slope in (0, 1), 1/2 at ``x = 0``. [-]

    Examples
    --------
    >>> float(smooth_positive_slope(0.0, 2.0))
    0.5
    """
    return 0.5 * (1.0 + x / np.sqrt(x * x + eps * eps))


@jitable
def smooth_clip(x: Any, lo: Any, hi: Any, eps: Any) -> Any:
    """Smooth clip of ``x`` to ``[lo, hi]`` (smooth max then smooth min).

    Parameters
    ----------
    x : float or ndarray
        Argument. [any unit]
    lo, hi : float or ndarray
        Bounds, ``hi - lo >> eps``. [unit of x]
    eps : float or ndarray
        Regularisation width, > 0. [unit of x]

    Returns
    -------
    float or ndarray
        Within ``eps/2`` of ``clip(x, lo, hi)`` (up to ``eps`` near a bound). [unit of x]

    Examples
    --------
    >>> round(float(smooth_clip(3.0, 0.0, 1.0, 1e-9)), 9)
    1.0
    """
    return smooth_min(smooth_max(x, lo, eps), hi, eps)


@jitable
def smooth_step(x: Any, width: Any) -> Any:
    """Smooth Heaviside step ``(1 + tanh(x / width)) / 2``.

    Parameters
    ----------
    x : float or ndarray
        Argument; the step is centred at 0. [any unit]
    width : float or ndarray
        Transition width, > 0 (0.12 -> 0.88 over ``[-width, width]``). [unit of x]

    Returns
    -------
    float or ndarray
        Value in [0, 1] (saturates to 0 or 1 in floating point for |x| >> width). [-]

    Examples
    --------
    >>> float(smooth_step(0.0, 1.0))
    0.5
    """
    return 0.5 * (1.0 + np.tanh(x / width))
