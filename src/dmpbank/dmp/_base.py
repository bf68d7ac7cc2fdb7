"""What the four DMP classes share: meta-parameters, their validation and their serialisation."""

from __future__ import annotations

from typing import Any, ClassVar

from dmpbank.dmp._params import PAPER_PRESET, resolve_meta
from dmpbank.dmp._validate import check_choice, check_positive
from dmpbank.errors import InputError

__all__ = ["RHYTHMIC_META", "Primitive", "check_count"]

#: Meta-parameters of the rhythmic DMPs (position and quaternion).
RHYTHMIC_META = (
    "n_basis",
    "learner",
    "alpha_z",
    "beta_z",
    "sigma",
    "width_domain",
    "regularization",
    "oversample",
    "substeps",
)

#: The paper's kernel width and the kernel count it is meant for (docs/method.md section 2).
PAPER_SIGMA = 0.0128
PAPER_N_BASIS = 50

#: Meta-parameters a preset sets (the others are plain keywords).
PRESET_KEYS = frozenset(
    {"formulation", "learner", "alpha_z", "beta_z", "alpha_x", "sigma", "centres", "width_domain"}
)

#: Choices of the string meta-parameters.
_CHOICES: dict[str, tuple[str, ...]] = {
    "formulation": ("robust", "classic"),
    "learner": ("ridge", "lwr"),
    "centres": ("time", "phase"),
}


#: Meta-parameter sets already validated, keyed by class and keywords (values are the attributes).
_VALIDATED: dict[tuple[Any, ...], dict[str, Any]] = {}


def check_count(value: int, name: str) -> int:
    """A positive integer, or an InputError naming ``name``."""
    if int(value) != value or value < 1:
        raise InputError(f"{name} must be a positive integer, got {value!r}")
    return int(value)


class Primitive:
    """Meta-parameter handling of a DMP class (an estimator: ``__init__`` stores, ``fit`` learns).

    Subclasses list their meta-parameters in ``META`` (the keys of :meth:`meta_parameters`, the
    order of ``to_arrays``) and call :meth:`_setup` from ``__init__``.
    """

    META: ClassVar[tuple[str, ...]]
    MIN_BASIS: ClassVar[int] = 2
    RHYTHMIC: ClassVar[bool] = False
    #: Width domains of the kernels of this kind of DMP.
    WIDTH_DOMAINS: ClassVar[tuple[str, ...]] = ("time", "phase")

    n_basis: int
    sigma: float

    def _setup(self, n_basis: int, preset: str | None, **given: Any) -> None:
        try:
            # Values with their types (True == 1 but is not the same setting), and the preset's
            # current contents (the preset dict is public).
            key: tuple[Any, ...] | None = (
                type(self),
                type(n_basis),
                n_basis,
                preset,
                tuple(sorted(PAPER_PRESET.items())) if preset == "paper" else None,
                *((name, type(value), value) for name, value in sorted(given.items())),
            )
            hash(key)
        except TypeError:  # an unhashable value: validate it below, it is not kept
            key = None
        known = _VALIDATED.get(key) if key is not None else None
        if known is not None:  # a dataset's records repeat a few meta-parameter sets
            self.__dict__.update(known)
            return
        self._validate(n_basis, preset, **given)
        if key is not None:
            if len(_VALIDATED) >= 256:
                _VALIDATED.clear()
            _VALIDATED[key] = {name: getattr(self, name) for name in (*self.META, "preset")}

    def _validate(self, n_basis: int, preset: str | None, **given: Any) -> None:
        if int(n_basis) != n_basis or n_basis < self.MIN_BASIS:
            raise InputError(f"n_basis must be an integer >= {self.MIN_BASIS}, got {n_basis!r}")
        self.n_basis = int(n_basis)
        self.preset = preset
        meta = resolve_meta(preset, {k: v for k, v in given.items() if k in PRESET_KEYS})
        for name in self.META:
            if name == "n_basis":
                continue
            value = meta[name] if name in PRESET_KEYS else given[name]
            if name == "sigma" and value is None:
                value = (
                    PAPER_SIGMA * PAPER_N_BASIS / self.n_basis
                    if self.RHYTHMIC
                    else PAPER_SIGMA * (PAPER_N_BASIS - 1) / (self.n_basis - 1)
                )
            if name in _CHOICES:
                value = check_choice(value, name, _CHOICES[name])
            elif name == "width_domain":
                value = check_choice(value, name, self.WIDTH_DOMAINS)
            elif name in ("alpha_z", "beta_z", "alpha_x", "sigma"):
                value = check_positive(value, name)
            elif name in ("oversample", "substeps"):
                value = check_count(value, name)
            elif name in ("regularization", "closed_tol"):
                value = float(value)
            setattr(self, name, value)

    def meta_parameters(self) -> dict[str, Any]:
        """All meta-parameters as plain values (``vertical_axis`` None is stored as -1)."""
        out = {name: getattr(self, name) for name in self.META}
        if "vertical_axis" in out and out["vertical_axis"] is None:
            out["vertical_axis"] = -1
        return out

    @classmethod
    def _meta_from_arrays(cls, arrays: dict[str, Any]) -> dict[str, Any]:
        """Constructor keywords from a ``to_arrays`` dict (KeyError if one is missing)."""
        out: dict[str, Any] = {}
        for name in cls.META:
            value = arrays[name]
            if name == "vertical_axis":
                value = None if int(value) < 0 else int(value)
            elif name in ("n_basis", "oversample", "substeps"):
                value = int(value)
            elif isinstance(value, (bytes, str)):
                value = value.decode() if isinstance(value, bytes) else str(value)
            else:
                value = float(value)
            out[name] = value
        return out
