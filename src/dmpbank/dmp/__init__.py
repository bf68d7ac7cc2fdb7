"""Dynamic Movement Primitives: discrete, rhythmic and orientation, with exact batched rollouts.

Notation (fixed across the package): ``t`` time in seconds, ``tau`` the temporal scale,
``s = (t - t0) / tau`` normalised time, ``x = exp(-alpha_x s)`` the discrete phase, ``phi`` the
rhythmic phase angle, ``y`` position, ``g`` goal (discrete) or anchor (rhythmic), ``y0`` start,
``w`` weights of shape (n_basis, n_dims). Arrays are (n_steps, n_dims) for one trajectory and
(n_goals, n_steps, n_dims) for a batch. Quaternions are (..., 4) in (w, x, y, z) order.

Classes
-------
DiscreteDMP            point-to-point movements (paper Eq. 1-3)
RhythmicDMP            periodic movements (paper Eq. 4-5)
QuaternionDMP          discrete unit-quaternion orientation DMP
RhythmicQuaternionDMP  periodic unit-quaternion orientation DMP

Functions
---------
estimate_period        fundamental period of a demonstration
clear_caches           forget the per-grid responses and Fourier series shared by all DMPs

Presets
-------
PAPER_PRESET           the paper's meta-parameters (``preset="paper"``)
"""

from dmpbank.dmp._base import _VALIDATED
from dmpbank.dmp._basis import IllConditionedWarning, _centres_time, _fourier_features
from dmpbank.dmp._discrete import DegenerateDemoWarning, DiscreteDMP
from dmpbank.dmp._params import PAPER_PRESET
from dmpbank.dmp._quaternion import QuaternionDMP, RhythmicQuaternionDMP, limit_cycles
from dmpbank.dmp._rhythmic import RhythmicDMP, estimate_period
from dmpbank.dmp._system import _frequency_response, foh_step, grid_plan


def clear_caches() -> None:
    """Forget the computations shared by all DMP objects of the process.

    Discrete DMPs share what their responses on a time grid do not owe to the weights
    (``_system.grid_plan``) and their kernel centres, rhythmic DMPs the Fourier series of
    their kernels (``VonMisesBasis.fourier``); the first-order-hold matrices of each grid step
    (``_system.foh_step``), the spring's frequency response (``_system._frequency_response``)
    and the validation of each meta-parameter set are kept too. Each DMP object also keeps its
    own responses per grid. Clear before timing a cold start; results do not depend on it.
    """
    grid_plan.cache_clear()
    _fourier_features.cache_clear()
    _centres_time.cache_clear()
    foh_step.cache_clear()
    _frequency_response.cache_clear()
    _VALIDATED.clear()


__all__ = [
    "PAPER_PRESET",
    "DegenerateDemoWarning",
    "DiscreteDMP",
    "IllConditionedWarning",
    "QuaternionDMP",
    "RhythmicDMP",
    "RhythmicQuaternionDMP",
    "clear_caches",
    "estimate_period",
    "limit_cycles",
]
