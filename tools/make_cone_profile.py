"""Write profiles/cone_1_40.txt: the flangeless 1:40 cone, the classical test wheel of
stability codes (a theoretical conical wheel given as a profile file).

Run from the repository root: ``python tools/make_cone_profile.py``. The file is written by
:func:`bogiesim.analysis.stability.write_cone_profile`; ``tests/test_profiles.py`` checks
that the shipped file is what this writes.
"""

from __future__ import annotations

from pathlib import Path

from bogiesim.analysis.stability import write_cone_profile

ROOT = Path(__file__).resolve().parents[1]
CONE_1_40 = {
    "slope": 1.0 / 40.0,
    "comment": "1:40, the rail inclination: on UIC60 1:40 (1435 mm, 1360 mm) it touches the "
    "crown centre;\n# there its equivalent conicity is 0.02564 (the wheelset's roll moves the "
    "contact points)",
}

if __name__ == "__main__":
    path = write_cone_profile(ROOT / "profiles" / "cone_1_40.txt", **CONE_1_40)
    print(f"wrote {path}")
