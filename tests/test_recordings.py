"""Recordings render in a real browser, offline, framed on the arm and the part.

Each recording is rendered three times in headless Chromium with the network cut off, at the
end of its animation: as written, with the part hidden (`/polystab`: the polytope, the
selected facet, the trail and the path) and with the arm hidden (`/drake`). The pixels that
change are what the part and the arm cover; both must fill a real share of the view.
"""

import numpy as np
import pytest
from chromium import CHROMIUM, MISSING, Screenshot, WithScript

import polystab_drake as ps

pytestmark = pytest.mark.skipif(CHROMIUM is None, reason=MISSING)

SCRIPT = "viewer.animator.pause(); viewer.animator.seek(1e9); {hide} viewer.set_dirty();"
HIDE = (
    'viewer.handle_command({{type: "set_property", path: "{path}", property: "visible", '
    "value: false}});"
)
# Smallest shares of the 900 x 700 view; measured (pytest -s prints them) on 0.3 s
# recordings: plane_point part 21 %, arm 7.8 %; cube_path part 5.3 %, arm 14.7 % (on 1.5 s
# ones: 22 %, 7.6 %; 5.6 %, 12.5 %).
MIN_PART_SHARE = 0.03
MIN_ARM_SHARE = 0.03
# A short recording: the camera is framed on the whole run (the arm at its start and end, the
# part, the trail) whatever its length, and Chromium's software WebGL takes 2-3 times as long
# on a 1.5 s one (50-80 s against 25 s a screenshot, measured on a loaded 2-core machine).
DURATION = 0.3


def _Covered(full: np.ndarray, hidden: np.ndarray) -> float:
    return float(np.mean(np.max(np.abs(full - hidden), axis=2) > 0.03))


@pytest.mark.parametrize("name", ["plane_point", "cube_path"])
def test_recording_frames_part_and_arm(name, tmp_path):
    page = tmp_path / f"{name}.html"
    ps.simulate(ps.LoadScenario(filename=name), duration=DURATION, html_path=page)
    shots = {}
    for key, hide in (("full", ""), ("part", "/polystab"), ("arm", "/drake")):
        variant = WithScript(
            page,
            tmp_path / f"{name}_{key}.html",
            SCRIPT.format(hide=HIDE.format(path=hide) if hide else ""),
        )
        shots[key] = Screenshot(variant, tmp_path / f"{name}_{key}.png")
    full = shots["full"]
    assert full.std() > 0.02, "the page rendered blank"
    part, arm = _Covered(full, shots["part"]), _Covered(full, shots["arm"])
    print(f"{name}: part {part:.1%}, arm {arm:.1%} of the view")
    assert part >= MIN_PART_SHARE, f"the part covers {part:.1%} of the view"
    assert arm >= MIN_ARM_SHARE, f"the arm covers {arm:.1%} of the view"
