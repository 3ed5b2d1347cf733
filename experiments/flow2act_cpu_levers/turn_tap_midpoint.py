#!/usr/bin/env python3
"""Where turn_tap's one-step first action goes: at the right handle, the wrong one, or between them.

Reads `flow2act_action_error --samples CSV` files (turn_tap, test scenes) and prints, for keyframe 0,
the mean distance of the predicted position from the expert's, from the midpoint between the two
handles and from the other handle.

The scenes' tap poses are not in the demos, so the handles are found from the expert's action:
keyframe 0 is 10 cm above the chosen handle (tasks/turn_tap.cc), its fingers open along the handle's
bar, which at the start lies along the tap base's x axis, and the handles sit at y = +-14 cm in the
base frame. That fixes the base's y axis up to its sign, so the midpoint is one of expert +- 14 cm
along it (the other candidate is outside the tap) and the other handle one of expert +- 28 cm; each
distance is to the nearer candidate, which can only make it smaller.
Usage: turn_tap_midpoint.py SAMPLES.csv...
"""
import csv
import sys

import numpy as np

HANDLE_Y = 0.14  # tasks/turn_tap.cc, kHandleY


def rotation(w, x, y, z):
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def main(paths):
    for path in paths:
        rows = [r for r in csv.DictReader(open(path)) if r["task"] == "turn_tap" and r["keyframe"] == "0"]
        if not rows:
            sys.exit(f"turn_tap_midpoint: '{path}' has no turn_tap keyframe-0 rows; expected a --samples CSV")
        to_expert, to_midpoint, to_other = [], [], []
        for r in rows:
            expert = np.array([float(r["expert_" + a]) for a in "xyz"])
            predicted = np.array([float(r["predicted_" + a]) for a in "xyz"])
            bar = rotation(*(float(r["expert_q" + a]) for a in "wxyz"))[:, 1]  # the fingers' opening axis
            bar[2] = 0
            bar /= np.linalg.norm(bar)
            base_y = np.array([-bar[1], bar[0], 0.0])
            to_expert.append(100 * np.linalg.norm(predicted - expert))
            to_midpoint.append(100 * min(np.linalg.norm(predicted - (expert + s * HANDLE_Y * base_y)) for s in (1, -1)))
            to_other.append(100 * min(np.linalg.norm(predicted - (expert + s * 2 * HANDLE_Y * base_y)) for s in (1, -1)))
        print(f"{path}: {len(rows)} scenes; first action to the expert's {np.mean(to_expert):.1f} cm, "
              f"to the midpoint between the handles {np.mean(to_midpoint):.1f} (median {np.median(to_midpoint):.1f}), "
              f"to the other handle {np.mean(to_other):.1f}; scenes within 5 cm of the expert "
              f"{sum(d <= 5 for d in to_expert)}, of the midpoint {sum(d <= 5 for d in to_midpoint)}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
