"""Column and index constants shared by the contact-search kernel and its callers.

See ``docs/architecture.md`` for the meaning of every column. Kept in a module
of plain integers so that numba kernels and Python code import the same names.
"""

# --- columns of the contact-point array filled by wheel_contact_points -------
F_X = 0  # contact point relative to the wheel centre, track axes [m] (lead)
F_Y = 1
F_Z = 2
F_NX = 3  # unit normal, from the rail into the wheel, track axes
F_NY = 4
F_NZ = 5
F_S = 6  # lateral position on the wheel profile (from the tread datum) [m]
F_U = 7  # lateral position on the rail profile (from the head centreline) [m]
F_YTRACK = 8  # lateral position from the track centreline [m]
F_GAMMA = 9  # contact angle [rad], + pushes the wheel toward the track centre
F_R = 10  # rolling radius [m]
F_PEN = 11  # normal penetration [m], > 0 in contact
F_KW = 12  # wheel profile curvature [1/m], + convex
F_KR = 13  # rail profile curvature [1/m], + convex
F_A = 14  # Hertz constant A of h = A x^2 + B y^2 (x rolling) [1/m]
F_B = 15  # Hertz constant B (y lateral) [1/m]
F_THETA = 16  # angular position on the wheel from its lowest point [rad]
F_REGION = 17  # 0 tread, 1 flange
F_GAP = 18  # signed vertical gap at the minimum, rail-local vertical [m] (< 0 in contact)
NFIELDS = 19

#: most contact points returned per wheel
MAXPTS = 4

REGION_TREAD = 0
REGION_FLANGE = 1

# --- entries of the wheel/rail assembly vector ``wr`` ------------------------
WR_SIDE = 0  # -1 left, +1 right
WR_D = 1  # lateral distance of the tread datum from the wheelset centre [m]
WR_R0 = 2  # nominal rolling radius [m]
WR_YRAIL = 3  # lateral distance of the rail-head centreline origin from the track centre [m]
WR_ZRAIL = 4  # depth of the rail-head origin below the rail-top plane [m]
WR_INCL = 5  # rail inclination toward the track centre [rad]
WR_SSPLIT = 6  # split line between tread (s > s_split) and flange (s <= s_split) [m]
WR_DS = 7  # strip spacing of the coarse search [m]
WR_SLO = 8  # lateral range of the wheel profile searched [m]
WR_SHI = 9
WR_CINCL = 10  # cos and sin of the inclination, precomputed for the kernel
WR_SINCL = 11
NWR = 12

# --- entries of the contact-parameter vector ``cpar`` --------------------------------
# Every scalar parameter of the per-wheel contact (``_wheel_contact_kernel.wheel_contact``)
# in one float64 array, built once by ``bogiesim.contact.parameters.contact_parameters``.
# New entries are appended at the end (NCP grows; the kernel signature does not change).
CP_ESTAR = 0  # E* = E / (2 (1 - nu^2)) [Pa]
CP_GMOD = 1  # shear modulus G [Pa]
CP_NU = 2  # Poisson's ratio [-]
CP_MU_TREAD = 3  # friction coefficients of the tread and flange regions [-]
CP_MU_FLANGE = 4
CP_HC = 5  # Hunt-Crossley normal contact damping factor alpha [s/m]
CP_CREEP = 6  # creep-force model id (bogiesim.contact.creep.MODELS)
CP_NX = 7  # FASTSIM grid: elements along each strip, number of strips
CP_NY = 8
CP_NORMAL = 9  # normal-contact model id (bogiesim.contact.parameters.NORMAL_MODELS)
CP_STRIP_DS0 = 10  # strip models: cell length in the wheel profile coordinate [m]
CP_STRIP_WFINE = 11  # strip models: strip width on the steep flange root and face [m]
CP_STRIP_NX = 12  # strip models: FASTSIM elements along each strip
NCP = 13

NORMAL_HERTZ = 0
NORMAL_ELASTIC_STRIPS = 1
NORMAL_KIK_PIOTROWSKI = 2
