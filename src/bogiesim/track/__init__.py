"""Track: sections, curvature, cant and irregularities (and the kernel that evaluates them).

The names below are the public API (``from bogiesim.track import Track``); the geometry
lives in :mod:`bogiesim.track.track`, the irregularity spectra in
:mod:`bogiesim.track.irregularity`, the numba evaluation in :mod:`._track_kernel`. They are
imported on first use, so that the scenario schema can read the spectrum names from
:mod:`.irregularity` without importing the geometry (which imports the scenario).
"""

__all__ = [
    "G_STANDARD",
    "RAIL_CENTRE_DISTANCE",
    "SPECTRA",
    "Track",
    "TrackTable",
    "read_irregularity",
]


def __getattr__(name: str):
    if name == "SPECTRA":
        from bogiesim.track import irregularity

        return irregularity.SPECTRA
    if name in __all__:
        from bogiesim.track import track

        return getattr(track, name)
    raise AttributeError(f"module 'bogiesim.track' has no attribute {name!r}")
