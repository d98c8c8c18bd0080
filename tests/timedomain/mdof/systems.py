"""Small structures the multi-DOF time-domain tests share (built from the physics, with
no relation to the presets' numbers unless named so)."""

from __future__ import annotations

import numpy as np

from hbfric.model import Harmonic, Track
from hbfric.structure import Contact, Structure, TrackInput


def chain3(*, damped: bool = True, delay: float = 0.013) -> Structure:
    """Three masses in a chain on the ground, the first driven through a spring/damper by
    the track; contact ``a`` between masses 1 and 2, contact ``b`` from mass 3 to the
    (delayed) track."""
    M = np.diag([2.0, 1.5, 1.0])
    k1, k2, k3 = 400.0, 300.0, 250.0
    K = np.array([[k1 + k2, -k2, 0.0], [-k2, k2 + k3, -k3], [0.0, -k3, k3]])
    C = (0.002 * K + 0.05 * np.diag([1.0, 0.0, 2.0])) if damped else np.zeros((3, 3))
    return Structure(
        dofs=("m1", "m2", "m3"),
        M=M,
        K=K,
        C=C,
        contacts=(Contact("a", (1.0, -1.0, 0.0), 0.3, 0.25, 4.0),
                  Contact("b", (0.0, 0.0, 1.0), 0.4, 0.3, 3.0, track_gain=1.0, delay_s=delay)),
        inputs=(TrackInput("drive", (1.0, 0.0, 0.0), 500.0, 2.0, delay_s=0.004),),
        name="chain3",
    )


def two_track(freq_hz: float = 2.1, amp_m: float = 0.02) -> Track:
    return Track((Harmonic(amp_m, freq_hz), Harmonic(0.15 * amp_m, 3.0 * freq_hz, 0.7)))
