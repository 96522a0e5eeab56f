"""Interval predictions of a scene: every vehicle's state bounded over a horizon."""

from __future__ import annotations

import math
import numbers
import operator
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from .agents import _core_env

#: The state components of a prediction, in order.
COMPONENTS = ("x", "y", "heading", "speed")
#: Simulation step, s.
DT = 1.0 / 15.0


@dataclass(frozen=True)
class Prediction:
    """Bounds ``lo <= state <= hi`` of every vehicle (ego first), frame and component:
    arrays of shape (vehicles, frames, 4), components :data:`COMPONENTS`, at times ``times``
    (s, frame 0 = now). The ego follows its nominal trajectory (lo = hi)."""

    lo: np.ndarray
    hi: np.ndarray
    times: np.ndarray

    @property
    def width(self) -> np.ndarray:
        """``hi - lo``."""
        return self.hi - self.lo


def predict(env, horizon: float = 2.0, predictor: str = "sound", actions: Optional[Sequence[int]] = None) -> Prediction:
    """Predicts the current scene of ``env`` over ``horizon`` seconds, for every θ in the
    linear vehicles' parameter box.

    The other vehicles are modelled as linear vehicles with unknown θ (highway-env's
    ``IntervalVehicle``), whatever drives them in the env. ``predictor`` is ``"sound"`` (a
    guaranteed enclosure), ``"observer"`` (the authors' interval observer) or ``"lpv"`` (the
    authors' LPV predictor). The ego plays ``actions`` (one per decision, then IDLE).
    """
    if isinstance(horizon, bool) or not isinstance(horizon, numbers.Real):
        raise TypeError(f"horizon = {horizon!r}: expected seconds")
    if not math.isfinite(float(horizon)):
        raise ValueError(f"horizon = {horizon!r}: expected a finite number of seconds")
    acts = []
    for a in ([] if actions is None else list(actions)):
        try:
            acts.append(operator.index(a))
        except TypeError:
            raise TypeError(f"action {a!r}: expected an integer index in 0..5") from None
    lo, hi, vehicles, frames = _core_env(env).predict(float(horizon), predictor, acts)
    shape = (vehicles, frames, len(COMPONENTS))
    return Prediction(
        lo=np.frombuffer(lo, dtype="<f8").reshape(shape).copy(),
        hi=np.frombuffer(hi, dtype="<f8").reshape(shape).copy(),
        times=np.arange(frames) * DT,
    )
