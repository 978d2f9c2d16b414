"""numba kernel: the friction torque of a free flange ring's bearing (docs/dynamics.md).

One implementation of the law, called by the bogie right-hand side
(:mod:`bogiesim.simulation._rhs_kernel`) and the flange-contact rig
(:mod:`bogiesim.experiments._rig_kernel`). Imports: math and the numba flags only.
"""

from __future__ import annotations

import math

from bogiesim._numba import jit


@jit
def ring_bearing_torque(delta_omega, ring_load, mu, diameter, drag, slip):
    """Friction torque [N m] of the bearing on the flange ring, about the axle.

    T = -(μ_b |F| d/2 + T_drag) tanh(ΔΩ / ω_s): the load-dependent rolling-bearing friction
    moment μ_b F d/2 (the constant-coefficient bearing friction model of the SKF rolling
    bearings catalogue, M = 0.5 μ P d, with P the radial load, here the ring's contact load)
    plus the load-independent seal drag, with the Coulomb sign of the relative spin
    regularised over ω_s. The ring gets T, the body it rides on -T (action = reaction).

    Parameters
    ----------
    delta_omega : float
        Spin rate of the ring minus that of the body it rides on [rad/s].
    ring_load : float
        Load carried by the ring: the normal force of its contact points [N].
    mu, diameter, drag, slip : float
        Bearing friction coefficient [-], mean bearing diameter d [m], seal drag torque
        T_drag [N m], regularisation speed ω_s [rad/s] (> 0).
    """
    return -(mu * abs(ring_load) * 0.5 * diameter + drag) * math.tanh(delta_omega / slip)
