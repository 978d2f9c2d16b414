"""The contact-parameter vector ``cpar`` of the per-wheel contact kernel, built in one place.

:func:`contact_parameters` turns the engineer's choices (materials, friction, normal and
creep model, FASTSIM grid, normal damping) into the float64 array that
:func:`bogiesim.contact._wheel_contact_kernel.wheel_contact` reads through the index
constants ``CP_*`` of :mod:`bogiesim.contact.fields`. The bogie model
(:mod:`bogiesim.simulation.model`) and the flange-contact rig
(:mod:`bogiesim.experiments.flange_contact`, and the climb test through it) both call it, so
the two always solve the same contact.
"""

from __future__ import annotations

import math

import numpy as np

from bogiesim.contact.creep import model_id
from bogiesim.contact.fields import (
    CP_CREEP,
    CP_ESTAR,
    CP_GMOD,
    CP_HC,
    CP_MU_FLANGE,
    CP_MU_TREAD,
    CP_NORMAL,
    CP_NU,
    CP_NX,
    CP_NY,
    CP_STRIP_DS0,
    CP_STRIP_NX,
    CP_STRIP_WFINE,
    NCP,
    NORMAL_ELASTIC_STRIPS,
    NORMAL_HERTZ,
    NORMAL_KIK_PIOTROWSKI,
)
from bogiesim.contact.hertz import effective_modulus
from bogiesim.contact.strips import check_strip_grid

#: steel wheel and rail (docs/architecture.md, "Default materials")
E_STEEL = 210.0e9  # [Pa]
NU_STEEL = 0.28  # [-]

#: Hunt-Crossley normal contact damping N = N_elastic (1 + alpha * approach rate) [s/m].
#: At the static wheel load the Hertz spring is k = 1.5 N/delta ~ 1.1e9 N/m and
#: alpha = 10 s/m gives c = alpha N ~ 6.8e5 N s/m, a damping ratio of ~0.25 of the wheelset
#: bouncing on the rails (~120 Hz). Measured: with alpha = 1.5 s/m (ratio 0.04) the leading
#: wheelset of curve_R250 (solid, TKS) rattled in flange contact, its wheel loads swinging
#: between 0 and 250 kN at ~100 Hz; with 10 s/m the same run settles to steady forces. The
#: factor is continuous at first contact (the force starts from zero with the penetration).
CONTACT_DAMPING = 10.0

#: the same factor for the strip models [s/m]. Their contact is stiffer where it is
#: conformal (the flange root and face: the patch grows quickly with the overlap, k >> 1.5 N/d),
#: so alpha N is a smaller fraction of critical there. Measured on the TKS solid bogie in the
#: R = 250 m curve at 70 km/h (tests/test_simulate.py's steady curve): with 10 s/m the leading
#: outer wheel runs into a 55 Hz limit cycle in flange contact (lateral force 19-70 kN), with
#: 30 s/m a residual 8 kN one, with 50 s/m it settles to the Hertz run's steady force (34.8 kN
#: against 35.0 kN). The vertical bounce on the tread is then about critically damped.
STRIP_DAMPING = 50.0

#: strip grid of the strip models in the dynamics (bogie model, flange rig): 1.5 mm cells on
#: the tread, 0.35 mm strips on the flange root and face, 10 FASTSIM elements along a strip,
#: chosen by measurement for the speed budget (kik_piotrowski at most twice the Hertz path per
#: right-hand-side call of curve_R250: benchmarks/bench_contact_strips.py); against the
#: 4 times finer grid the normal force at a given pose is within 14 % (a narrow tread patch
#: 4 mm wide), 5 % at the flange (tests/contact/test_strips.py). The contact command and the
#: validation use bogiesim.contact.strips.DEFAULT_DS0 / DEFAULT_WFINE (0.5 / 0.15 mm).
DYNAMICS_DS0 = 1.5e-3  # [m]
DYNAMICS_WFINE = 0.35e-3  # [m]
DYNAMICS_STRIP_NX = 10

#: normal-contact model name -> integer id (``cpar[CP_NORMAL]``; bogiesim.contact.tables.
#: contact_tables gives the model's tables, whose type chooses the compiled model):
#: Hertz at every gap minimum; the elastic strips; the local strip model (docs/contact_mechanics.md)
NORMAL_MODELS: dict[str, int] = {
    "hertz": NORMAL_HERTZ,
    "elastic_strips": NORMAL_ELASTIC_STRIPS,
    "kik_piotrowski": NORMAL_KIK_PIOTROWSKI,
}


def normal_model_id(name: str) -> int:
    """Integer id of the normal-contact model ``name``; unknown names list the valid ones."""
    try:
        return NORMAL_MODELS[name]
    except KeyError:
        raise ValueError(
            f"unknown normal-contact model {name!r}; valid models: {', '.join(NORMAL_MODELS)}"
        ) from None


def contact_parameters(
    *,
    mu_tread: float,
    mu_flange: float,
    creep_model: str = "fastsim",
    nx: int = 20,
    ny: int = 20,
    normal: str = "hertz",
    E: float = E_STEEL,
    nu: float = NU_STEEL,
    damping: float | None = None,
    strip_cell: float = DYNAMICS_DS0,
    strip_fine: float = DYNAMICS_WFINE,
    strip_nx: int = DYNAMICS_STRIP_NX,
) -> np.ndarray:
    """The contact-parameter vector ``cpar`` (float64[NCP], indices ``CP_*``).

    Parameters
    ----------
    mu_tread, mu_flange : float
        Friction coefficients of the tread and flange regions [-], in (0, 2).
    creep_model : str
        Creep-force model (``bogiesim.contact.creep.MODELS``).
    nx, ny : int
        FASTSIM grid: elements along each strip and number of strips, 1 to 1000.
    normal : str
        Normal-contact model (:data:`NORMAL_MODELS`).
    E, nu : float
        Young's modulus [Pa] and Poisson's ratio [-] of wheel and rail (the same steel).
    damping : float, optional
        Hunt-Crossley factor alpha [s/m], >= 0; default :data:`CONTACT_DAMPING` for Hertz,
        :data:`STRIP_DAMPING` for the strip models.
    strip_cell, strip_fine : float
        Strip grid of the strip models [m]: cell length in s (the strip width on the tread)
        and the strip width on the steep flange root and face; default the dynamics grid
        (:data:`DYNAMICS_DS0`, :data:`DYNAMICS_WFINE`).
    strip_nx : int
        FASTSIM elements along each strip of the strip models (1 to 1000).

    Raises ``ValueError`` naming the offending argument.
    """
    for name, val in (("mu_tread", mu_tread), ("mu_flange", mu_flange)):
        if not (0.0 < val < 2.0):
            raise ValueError(f"{name} must be in (0, 2), got {val!r}")
    for name, val in (("nx", nx), ("ny", ny)):
        if int(val) != val or not (1 <= val <= 1000):
            raise ValueError(f"{name} must be an integer in 1..1000, got {val!r}")
    if damping is None:
        damping = CONTACT_DAMPING if normal == "hertz" else STRIP_DAMPING
    if not (math.isfinite(damping) and damping >= 0.0):
        raise ValueError(f"damping must be a finite factor >= 0 [s/m], got {damping!r}")
    check_strip_grid(strip_cell, strip_fine)
    if int(strip_nx) != strip_nx or not (1 <= strip_nx <= 1000):
        raise ValueError(f"strip_nx must be an integer in 1..1000, got {strip_nx!r}")
    cpar = np.zeros(NCP)
    cpar[CP_ESTAR] = effective_modulus(E, nu)
    cpar[CP_GMOD] = E / (2.0 * (1.0 + nu))
    cpar[CP_NU] = nu
    cpar[CP_MU_TREAD] = mu_tread
    cpar[CP_MU_FLANGE] = mu_flange
    cpar[CP_HC] = damping
    cpar[CP_CREEP] = model_id(creep_model)
    cpar[CP_NX] = nx
    cpar[CP_NY] = ny
    cpar[CP_NORMAL] = normal_model_id(normal)
    cpar[CP_STRIP_DS0] = strip_cell
    cpar[CP_STRIP_WFINE] = strip_fine
    cpar[CP_STRIP_NX] = strip_nx
    return cpar
