"""The four configurations of thesis 7.1 and the thesis's published results (Tables 7, 8).

Only two switches differ between them, the system's real ones: haptic feedback (prism and
guide forces; viscosity stays on in all four, as in the thesis) and the calibration (camera:
T_DIVOT^CUT measured by the markers; CAD: 65 mm along x). The thesis's tables call SHNC "NCSH"
and SHSC "SCSH"; both spellings are accepted.
"""

from dataclasses import dataclass


class ConfigurationError(ValueError):
    """An unknown configuration name."""


@dataclass(frozen=True)
class Configuration:
    name: str
    haptic_feedback: bool
    camera_calibration: bool
    thesis_name: str  # as Tables 7 and 8 print it


CONFIGURATIONS = {
    "NCNH": Configuration("NCNH", False, False, "NCNH"),
    "SCNH": Configuration("SCNH", False, True, "SCNH"),
    "SHNC": Configuration("SHNC", True, False, "NCSH"),
    "SHSC": Configuration("SHSC", True, True, "SCSH"),
}
ALIASES = {"NCSH": "SHNC", "SCSH": "SHSC"}
ORDER = ("NCNH", "SCNH", "SHNC", "SHSC")

#: Table 7, global position error [mm]: mean, SD, printed "SD of the mean" (= SD / n).
THESIS_TABLE7 = {
    "NCNH": (0.127, 1.211, 0.303),
    "SHNC": (0.266, 0.561, 0.140),
    "SCNH": (-0.177, 0.957, 0.239),
    "SHSC": (0.153, 0.251, 0.063),
}
#: Table 8, diameter error against the 5 mm target [mm]: mean, SD, printed "SD of the mean".
THESIS_TABLE8 = {
    "NCNH": (0.300, 0.455, 0.114),
    "SHNC": (0.203, 0.259, 0.065),
    "SCNH": (0.273, 0.272, 0.068),
    "SHSC": (0.073, 0.289, 0.072),
}
THESIS_TRIALS = 4
TARGET_DIAMETER = 0.005  # m (thesis 7.2)


def parse_configurations(text):
    """'NCNH,SCNH,...' -> [Configuration]; raises ConfigurationError naming the bad one."""
    out = []
    for raw in str(text).split(","):
        name = ALIASES.get(raw.strip().upper(), raw.strip().upper())
        if name not in CONFIGURATIONS:
            allowed = ", ".join([*ORDER, *ALIASES])
            raise ConfigurationError(f"--configs: {raw.strip()!r} is not one of {allowed}")
        if name not in [c.name for c in out]:
            out.append(CONFIGURATIONS[name])
    if not out:
        raise ConfigurationError("--configs: no configuration given")
    return out
