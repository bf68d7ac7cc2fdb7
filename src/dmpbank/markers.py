"""The protocol's marker roles and the default labels the synthetic recorder writes.

A *role* is what the pipeline needs (for example ``"radial_styloid"``); a *label* is what a
lab's C3D file calls it (``"RWRR"`` here, ``"R_RSP"`` or ``"RRS"`` elsewhere). A marker map is a
dict role -> label; :data:`DEFAULT_MARKER_MAP` is the recorder's own. The marker set follows the
Rab upper-limb protocol (C7, both acromia, epicondyles, radial and ulnar styloids, hand) and adds
the jugular notch, which the shoulder frame needs, and three markers on each tool.
"""

from __future__ import annotations

__all__ = ["BODY_ROLES", "DEFAULT_MARKER_MAP", "TOOL_ROLES"]

#: Anatomical roles, in the order the recorder writes them.
BODY_ROLES: tuple[str, ...] = (
    "c7",  # spinous process of the 7th cervical vertebra
    "jugular",  # incisura jugularis (jugular notch of the sternum)
    "acromion_r",
    "acromion_l",
    "epicondyle_lat_r",
    "epicondyle_med_r",
    "radial_styloid_r",
    "ulnar_styloid_r",
    "hand_r",  # head of the 3rd metacarpal
)

#: Tool roles: three non-collinear markers per tool, so that a rotation about the tool axis is seen.
TOOL_ROLES: tuple[str, ...] = (
    "hammer_head",
    "hammer_grip",
    "hammer_flag",
    "screwdriver_tip",
    "screwdriver_grip",
    "screwdriver_flag",
)

#: role -> label written by ``dmpbank synthesize``.
DEFAULT_MARKER_MAP: dict[str, str] = {
    "c7": "C7",
    "jugular": "IJ",
    "acromion_r": "RSHO",
    "acromion_l": "LSHO",
    "epicondyle_lat_r": "RELL",
    "epicondyle_med_r": "RELM",
    "radial_styloid_r": "RWRR",
    "ulnar_styloid_r": "RWRU",
    "hand_r": "RHAN",
    "hammer_head": "HAM_HEAD",
    "hammer_grip": "HAM_GRIP",
    "hammer_flag": "HAM_FLAG",
    "screwdriver_tip": "SCR_TIP",
    "screwdriver_grip": "SCR_GRIP",
    "screwdriver_flag": "SCR_FLAG",
}
