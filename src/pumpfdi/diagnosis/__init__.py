"""Diagnosis: is the pump healthy, which fault, how severe, how sure (DESIGN.md "diagnosis/").

Model-based fault detection and identification on any Run, simulated or replayed from a log:
residual indicators at the Run's own operating conditions, an extended Kalman filter
estimating lumped health parameters with a reduced-order model, and scikit-learn estimators
that detect, isolate, size and flag unknown faults against a signature library.
"""

from __future__ import annotations
