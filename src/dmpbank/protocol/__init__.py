"""The paper's recording protocol as data, and a synthetic recorder that writes it as C3D.

Contents
--------
Protocol data (``docs/protocol.md`` gives the readings of the paper behind every number)
    :func:`default_protocol` -> :class:`Protocol` (subjects, shelf, targets, tasks,
    repetitions, 60 Hz); :class:`Subject`, :class:`Anthropometry`
    (:func:`anthropometry_from_stature`, Drillis-Contini / Winter stature ratios),
    :class:`Shelf`, :class:`Target`; :func:`elbow_flexion_deg` (reach check).
Simulation
    :func:`simulate_trial` -> :class:`Trial` (markers in the laboratory frame, events, and the
    ground truth: wrist, hand orientation, segments, gaps).
Recording
    :func:`synthesize` writes the C3D files, ``manifest.csv`` (:data:`MANIFEST_COLUMNS`) and
    ``truth.json``; :func:`write_c3d` writes one trial in float or scaled-integer storage.

Notation: the shoulder frame has its origin at the right acromion marker, y towards the left
acromion, x forward (the part of jugular - C7 orthogonal to y), z = x cross y (up); positions
``*_m`` in metres in that frame; C3D points in millimetres in the laboratory frame.
"""

from dmpbank.protocol._c3d import FLOAT_SCALE, INTEGER_SCALE, write_c3d
from dmpbank.protocol._kinematics import Trial, simulate_trial, trial_seed
from dmpbank.protocol._protocol import (
    Anthropometry,
    Protocol,
    Shelf,
    Subject,
    Target,
    anthropometry_from_stature,
    default_protocol,
    elbow_flexion_deg,
)
from dmpbank.protocol._synthesize import (
    MANIFEST_COLUMNS,
    MANIFEST_NAME,
    TRUTH_NAME,
    TRUTH_VERSION,
    SynthesisResult,
    synthesize,
    trial_filename,
    uses_integer_storage,
)

__all__ = [
    "FLOAT_SCALE",
    "INTEGER_SCALE",
    "MANIFEST_COLUMNS",
    "MANIFEST_NAME",
    "TRUTH_NAME",
    "TRUTH_VERSION",
    "Anthropometry",
    "Protocol",
    "Shelf",
    "Subject",
    "SynthesisResult",
    "Target",
    "Trial",
    "anthropometry_from_stature",
    "default_protocol",
    "elbow_flexion_deg",
    "simulate_trial",
    "synthesize",
    "trial_filename",
    "trial_seed",
    "uses_integer_storage",
    "write_c3d",
]
