"""``python -m bogiesim run SCENARIO [-o FILE] [--plot]``: simulate a scenario.

Shows a progress bar on the terminal (simulated distance and time, real-time factor),
writes the HDF5 result file (``out/<scenario name>.h5`` unless ``-o``) and prints a summary
table at the end: max Y/Q per wheel and its margin to Nadal's limit, max angle of attack,
share of time in flange contact, mean running resistance and friction power.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path

from bogiesim.cli import CommandError
from bogiesim.outputs import check_output_file, check_output_folder

#: scenario type -> the command that runs it
EXPERIMENT_COMMANDS = {
    "flange_climb": "'python -m bogiesim study climb --scenario {path}' (or the targets "
    "fig4b, fig6b)",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", type=Path, help="scenario file (YAML)")
    parser.add_argument(
        "-o", "--output", type=Path, default=None, help="result file (default out/<name>.h5)"
    )
    parser.add_argument(
        "--plot", action="store_true", help="also draw the standard figures next to the file"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


class ProgressBar:
    """A one-line terminal progress bar: fraction, simulated distance and time, speed."""

    def __init__(self, t_end: float, speed: float, start: float, stream=None, width: int = 30):
        self.t_end = t_end
        self.speed = speed
        self.start = start
        self.stream = stream or sys.stderr
        self.width = width
        self._last = 0.0

    def __call__(self, t: float, wall: float) -> None:
        now = time.monotonic()
        if now - self._last < 0.2 and t < self.t_end:
            return
        self._last = now
        frac = min(1.0, t / self.t_end) if self.t_end > 0 else 1.0
        filled = int(round(frac * self.width))
        rtf = t / wall if wall > 0 else 0.0
        self.stream.write(
            f"\r[{'#' * filled}{'.' * (self.width - filled)}] {100 * frac:5.1f}%  "
            f"s = {self.start + self.speed * t:7.1f} m  t = {t:6.3f} s  "
            f"{rtf:6.2f}x real time"
        )
        self.stream.flush()

    def close(self) -> None:
        self.stream.write("\n")
        self.stream.flush()


def summary_table(results, n_wheelsets: int | None = None) -> str:
    """The end-of-run table as text, or why there is none (no sample recorded).

    ``n_wheelsets``: default, every wheelset the file has (2 for a bogie, 4 for a vehicle on
    two bogies)."""
    from bogiesim.simulation.criteria import summary

    if results.time.size == 0:
        return "no summary: the run stopped before its first output sample"
    if n_wheelsets is None:
        n_wheelsets = sum(1 for k in results["criteria"] if k.startswith("wheelset"))
    s = summary(results, n_wheelsets)
    lines = [
        f"{'wheel':18s} {'max Y/Q':>8s} {'Nadal margin':>13s} {'(at contact)':>13s} "
        f"{'flange contact':>15s}",
    ]
    for w in range(1, n_wheelsets + 1):
        for side in ("left", "right"):
            d = s[f"wheelset{w}/{side}"]
            lines.append(
                f"{f'wheelset{w} {side}':18s} {d['max_Y_Q']:8.3f} {d['min_nadal_margin']:13.3f} "
                f"{d['min_nadal_margin_at_contact']:13.3f} "
                f"{100 * d['flange_contact_share']:14.1f}%"
            )
    for w in range(1, n_wheelsets + 1):
        aoa = s[f"wheelset{w}"]["max_abs_aoa"]
        lines.append(f"wheelset{w} max |angle of attack|: {aoa * 1e3:.2f} mrad")
    b = s["bogie"]
    lines.append(f"mean running resistance: {b['mean_running_resistance']:.1f} N")
    lines.append(f"mean friction power: {b['mean_friction_power'] / 1e3:.2f} kW")
    return "\n".join(lines)


def _terminate(signum, frame) -> None:
    raise KeyboardInterrupt(f"terminated by signal {signal.Signals(signum).name}")


def _compile(model, method: str) -> None:
    """Compile the kernels a run with the integrator ``method`` calls first (the right-hand
    side, the rigid contact pose, the integrator's block loop), before any file is open."""
    from bogiesim.sweep.worker import warm_up_model

    warm_up_model(model, method)


def _check_type(scenario, path: Path) -> None:
    """'run' runs ``type: run`` scenarios; the others name their own command."""
    if scenario.type == "run":
        return
    command = EXPERIMENT_COMMANDS.get(scenario.type, "its own command").format(path=path)
    raise CommandError(
        f"{path}: a scenario of type {scenario.type!r} is not run by 'run'; run it with {command}"
    )


def run(args: argparse.Namespace) -> int:
    from bogiesim._numba import compile_notice, exit_on_interrupt
    from bogiesim.scenario import load_scenario
    from bogiesim.simulation.model import build_model
    from bogiesim.simulation.results import FINISHED_STATUSES, load_results, result_destination
    from bogiesim.simulation.simulate import end_time, run_scenario
    from bogiesim.sweep.worker import COLD_COMPILE_S, run_kernels

    scenario = load_scenario(args.scenario)  # validated before anything is written
    _check_type(scenario, args.scenario)
    output = args.output or Path("out") / f"{scenario.name or args.scenario.stem}.h5"
    check_output_file(output, "-o" if args.output is not None else "output (default)")
    figures = output.parent / f"{output.stem}_figures"
    if args.plot:
        check_output_folder(figures, "--plot folder")
    model = build_model(scenario)
    method = scenario.run.solver.method
    if compile_notice(run_kernels(model, method), seconds=COLD_COMPILE_S):
        with exit_on_interrupt("stopped: interrupted while compiling; nothing was written"):
            _compile(model, method)
    t_end = end_time(model, scenario.run.end_time(model.track.length))
    bar = None if args.quiet else ProgressBar(t_end, model.speed, model.start_distance)
    # a batch system's SIGTERM stops the run like Ctrl-C: status "interrupted", valid file
    previous = signal.signal(signal.SIGTERM, _terminate)
    earlier = output.exists()  # an unfinished run must not replace it
    try:
        result = run_scenario(scenario, output, progress=bar, model=model)
    except RuntimeError as exc:  # no static equilibrium at the start pose, and the like
        raise CommandError(f"{args.scenario}: {exc}") from exc
    finally:
        signal.signal(signal.SIGTERM, previous)
        if bar is not None:
            bar.close()
    st = result.stats
    print(
        f"{result.status}: {result.message}\n"
        f"{st['method']}: {st['nsteps']} steps, {st['nfev']} right-hand-side calls, "
        f"{st['wall_time_s']:.1f} s wall, {st['real_time_factor']:.2f}x real time"
    )
    written = result_destination(output, result.status, final_exists=earlier)
    res = load_results(written)
    print(summary_table(res))
    if written != output:
        print(f"kept the earlier result {output}; this {result.status} run is in {written}")
    print(f"wrote {written}")
    if args.plot and res.time.size:
        from bogiesim.plots.results import standard_figures

        for path in standard_figures(res, figures):
            print(f"wrote {path}")
    elif args.plot:
        print("no figures: the run stopped before its first output sample")
    return 0 if result.status in FINISHED_STATUSES else 1
