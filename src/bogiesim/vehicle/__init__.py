"""The vehicle: parameter sets (:mod:`.parameters`), topology templates (:mod:`.topology`),
the table schema (:mod:`.fields`), wheel designs and state layout (:mod:`.bogie`) and the
assembly of the kernel's tables (:mod:`.assembly`).

``VehicleParameters`` and ``load_vehicle`` are imported on first use, so that a kernel that
imports the table constants of :mod:`.fields` loads nothing else.
"""

__all__ = ["VehicleParameters", "load_vehicle"]


def __getattr__(name: str):
    if name in __all__:
        from bogiesim.vehicle import parameters

        return getattr(parameters, name)
    raise AttributeError(f"module 'bogiesim.vehicle' has no attribute {name!r}")
