"""Result pictures that read at a glance (issue 14): names apart, ground hatched."""

from __future__ import annotations

import numpy as np

from mechsynth.report.plots import _label_places


def test_joint_names_are_placed_apart_from_each_other_and_from_the_joints():
    rng = np.random.default_rng(0)
    for _ in range(20):
        pts = rng.random((7, 2))
        pts[:3] = pts[0] + 0.01 * rng.random((3, 2))  # three joints nearly on each other
        joints = {f"J{i}": tuple(p) for i, p in enumerate(pts)}
        d = 0.05
        places = _label_places(joints, d)
        at = np.array([places[k] for k in joints])
        np.testing.assert_allclose(np.linalg.norm(at - pts, axis=1), d, rtol=1e-12)
        gaps = np.linalg.norm(at[:, None] - at[None, :], axis=2)[np.triu_indices(7, 1)]
        assert gaps.min() > 0.2 * d  # no two names on each other
        # the name sits no closer to another joint than to its own, where it can
        own = np.linalg.norm(at - pts, axis=1)
        other = np.array([np.delete(np.linalg.norm(pts - a, axis=1), i).min()
                          for i, a in enumerate(at)])
        assert np.mean(other >= 0.99 * own) >= 0.7
