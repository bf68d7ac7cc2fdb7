"""Meta-parameters: the defaults and the paper's preset."""

from __future__ import annotations

from typing import Any

from dmpbank.dmp._validate import check_choice

__all__ = ["PAPER_PRESET", "resolve_meta"]

#: The paper's meta-parameters (Sec. II): alpha_z = 20, beta_z = alpha_z / 4, alpha_x = alpha_z / 3,
#: sigma_z = 0.0128, r = 1, learned by LWR with the classic x (g - y0) scaling. sigma_z is read as
#: a standard deviation in normalised time t / tau with centres spaced equally in time (see
#: docs/method.md for why, and for the other readings).
PAPER_PRESET: dict[str, Any] = {
    "alpha_z": 20.0,
    "beta_z": 5.0,
    "alpha_x": 20.0 / 3.0,
    "sigma": 0.0128,
    "learner": "lwr",
    "formulation": "classic",
    "centres": "time",
    "width_domain": "time",
}

_DEFAULTS: dict[str, Any] = {
    "alpha_z": 20.0,
    "beta_z": 5.0,
    "alpha_x": 20.0 / 3.0,
    "sigma": None,
    "learner": "ridge",
    "formulation": "robust",
    "centres": "time",
    "width_domain": "time",
}


def resolve_meta(preset: str | None, given: dict[str, Any]) -> dict[str, Any]:
    """Merge explicit keywords over a preset over the defaults.

    Parameters
    ----------
    preset : {None, "paper"}
    given : dict
        Keywords the caller passed; ``None`` values mean "not given".
    """
    if preset is not None:
        check_choice(preset, "preset", ("paper",))
    base = dict(PAPER_PRESET if preset == "paper" else _DEFAULTS)
    base.update({k: v for k, v in given.items() if v is not None})
    return base
