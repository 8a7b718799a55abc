"""The `selfcause` command.

Every error a user can cause (a bad flag, a bad file, a bad value) ends with
exit status 2 and one line on stderr: `selfcause <command>: error: ...`.
Heavy imports (numba, pandas) happen inside the commands, so `--help` is quick.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import tempfile

from .params import INTERFERENCE_KINDS

LESION_CHOICES = ("interference-left", "interference-right", "environment-left", "environment-right")
# Flags whose values may start with '-' (negative coordinates, as users type them).
_VALUE_FLAGS = ("--light", "--probe", "--lam")


class UsageError(Exception):
    """A user's mistake: reported as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, not argparse's usage block
        raise UsageError(message)


def _join_negative_values(argv: list[str]) -> list[str]:
    """['--light', '-1.5,2'] -> ['--light=-1.5,2'], which argparse would reject as an option."""
    out, i = [], 0
    while i < len(argv):
        token = argv[i]
        if token in _VALUE_FLAGS and i + 1 < len(argv) and argv[i + 1].startswith("-") \
                and not argv[i + 1].startswith("--"):
            out.append(f"{token}={argv[i + 1]}")
            i += 2
        else:
            out.append(token)
            i += 1
    return out


def _add_condition_flags(p: argparse.ArgumentParser) -> None:
    where = p.add_mutually_exclusive_group(required=True)
    where.add_argument("--light", action="append", metavar="X,Y",
                       help="a light position, e.g. --light 3,0 or --light -1.5,2 (repeatable)")
    where.add_argument("--clock", action="store_true",
                       help="the 12 clock lights at radius 3 (light h at angle pi/2 - h*pi/6)")
    add_condition_args(p, "trial duration in time units (dt = 0.01, so T = 10 is 1000 steps)")


def add_condition_args(p: argparse.ArgumentParser, duration_help: str) -> None:
    """--interference, --lam and --duration, as every command that runs the model spells them."""
    p.add_argument("--interference", required=True, choices=INTERFERENCE_KINDS + ("custom",), metavar="KIND",
                   help="interference function psi(m): " + ", ".join(INTERFERENCE_KINDS)
                        + ", or custom with --psi")
    p.add_argument("--psi", default="", metavar="EXPR",
                   help="with --interference custom: psi as an expression of the motor value m, e.g. "
                        "'0.5*(1 + tanh(20*(abs(m) - 0.3)))' (numbers, m, + - * / **, abs exp log sqrt "
                        "tanh sin cos min max clip; values within [0, 1] for m in [-1, 1])")
    p.add_argument("--lam", required=True, type=float, metavar="L",
                   help="lambda in [0, 1]: weight of interference in the sensor input")
    p.add_argument("--duration", required=True, type=float, metavar="T", help=duration_help)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="selfcause",
        description="Simulate and evolve the light-seeking robot of Garner & Egbert (2022), "
                    "whose own motors leak into its light sensors.",
        epilog="Run 'selfcause COMMAND --help' for the flags of a command.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    sim = sub.add_parser(
        "simulate", help="record trajectories of one genome to CSV or Parquet",
        description="Run one genome on one or more lights and write every recorded variable "
                    "(one row per light and time sample) to a CSV or Parquet file.")
    sim.add_argument("--genome", required=True, metavar="FILE",
                     help="a genome file (selfcause.genome/1) or a population file (selfcause.population/1)")
    sim.add_argument("--index", type=int, default=0, metavar="I",
                     help="which member of a population file (default 0, the first)")
    _add_condition_flags(sim)
    sim.add_argument("--lesion", action="append", default=[], metavar="LESION",
                     help="switch off one side's interference or environment: "
                          + ", ".join(LESION_CHOICES) + "; or clamp neuron I's output sigma(y + beta): "
                          "neuron:I=mean (its mean over the intact run), neuron:I=VALUE (0..1), "
                          "optionally @T to clamp from time T on (repeatable, any combination)")
    sim.add_argument("--replay", action="append", default=[], metavar="SIDE,own|yoked:LIGHT|delayed:DT",
                     help="take that sensor's psi(t) from a recording of the run without replays: own "
                          "(the same light's), yoked:LIGHT (light LIGHT's; yoked:+K the light K places "
                          "further on), delayed:DT (its own, DT time units late); once per side")
    sim.add_argument("--probe", action="append", default=[], metavar="SIDE,KIND,ONSET,DURATION,AMPLITUDE",
                     help="add a probe stimulus to a sensor, e.g. right,spike-and-plateau,8,0.5,1; "
                          "KIND is spike, plateau, spike-and-plateau or square (repeatable)")
    sim.add_argument("--no-light", action="store_true",
                     help="remove the light: the sensors see only probes and interference")
    sim.add_argument("--out", required=True, metavar="FILE.csv|FILE.parquet",
                     help="output table; the extension picks the format")

    ev = sub.add_parser(
        "evaluate", help="mean fitness of every genome in a population",
        description="Score every genome of a population (lower is better: the time-weighted "
                    "mean squared distance to the light) and write "
                    '{"fitness": [one mean per genome, in file order], ...} as JSON.')
    ev.add_argument("--population", required=True, metavar="FILE",
                    help="a population file (or a genome file, as a population of one)")
    _add_condition_flags(ev)
    ev.add_argument("--out", required=True, metavar="FILE.json", help="output JSON file")

    # `serve` hands its flags to app.py's own parser (main() routes it before parsing).
    sub.add_parser("serve", help="open the explorer and its GA worker (the same as python app.py)",
                   add_help=False)

    from . import cli_beyond, cli_census, cli_evolve, cli_jobs, cli_sweep

    cli_evolve.add_commands(sub, COMMANDS)
    cli_jobs.add_commands(sub, COMMANDS)
    cli_sweep.add_commands(sub, COMMANDS)
    cli_census.add_commands(sub, COMMANDS)
    cli_beyond.add_commands(sub, COMMANDS)
    return parser


def _lights(args):
    from .sim import parse_lights

    return "clock" if args.clock else parse_lights(args.light)


def _atomic_write(path: str, write) -> None:
    """Write through a temporary file in the same folder, so a failure leaves nothing behind.

    The file gets the usual permissions (0666 less the umask, or an existing file's mode; mkstemp
    alone would leave it 0600), and a failure to write is reported against ``path``, not the
    temporary file.
    """
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UsageError(f"--out: folder {folder} does not exist")
    try:
        mode = os.stat(path).st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".selfcause-", suffix=os.path.splitext(path)[1])
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror, path) from None
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise OSError(exc.errno, exc.strerror or str(exc), path) from None
        raise


MAX_LIGHT_DISTANCE = 1e6
"""Lights farther from the origin than this are refused: the distances squared in the fitness would
overflow to inf for lights around 1e154, and nothing in the model is meaningful that far away."""
_BYTES_PER_VALUE = 8 * 3
"""A simulate's table costs about three float64 copies per value: the run, the frame, the writer's."""


def _check_lights_distance(lights) -> None:
    if lights == "clock":
        return
    for x, y in lights:
        if max(abs(x), abs(y)) > MAX_LIGHT_DISTANCE:
            raise UsageError(f"--light: {x:g},{y:g} is too far away; coordinates must be within "
                             f"±{MAX_LIGHT_DISTANCE:g}")


def _memory_available() -> int | None:
    """Bytes this process can still allocate: the system's available memory, or the address-space
    limit (ulimit -v) less what is mapped already, whichever is smaller (None if unknown)."""
    import resource

    found = []
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    found.append(int(line.split()[1]) * 1024)
        soft, _hard = resource.getrlimit(resource.RLIMIT_AS)
        if soft != resource.RLIM_INFINITY:
            with open("/proc/self/status") as fh:
                for line in fh:
                    if line.startswith("VmSize:"):
                        found.append(soft - int(line.split()[1]) * 1024)
    except (OSError, ValueError):
        pass
    return min(found) if found else None


def _check_simulate_memory(n_lights: int, duration: float, columns: int = 27) -> None:
    from .params import DT

    samples = int(round(duration / DT)) + 1
    need = n_lights * samples * columns * _BYTES_PER_VALUE
    available = _memory_available()
    if available is not None and need > available:
        raise UsageError(f"--duration {duration:g} on {n_lights} light(s) needs about {need / 2**30:.1f} GB "
                         f"of memory, more than the {max(available, 0) / 2**30:.1f} GB available; "
                         f"ask for a shorter --duration or fewer lights")


def cmd_simulate(args) -> None:
    from .genome import load_genome
    from .sim import Condition, Probe, Replay, simulate

    ext = os.path.splitext(args.out)[1].lower()
    if ext not in (".csv", ".parquet"):
        raise UsageError(f"--out: expected a .csv or .parquet file, got {args.out!r}")
    condition = Condition(interference=args.interference, lam=args.lam, duration=args.duration, psi=args.psi,
                          lesions=frozenset(args.lesion), probes=tuple(Probe.parse(p) for p in args.probe),
                          light_on=not args.no_light, replays=tuple(Replay.parse(r) for r in args.replay))
    lights = _lights(args)
    _check_lights_distance(lights)
    _check_simulate_memory(12 if lights == "clock" else len(lights), condition.duration)
    genome = load_genome(args.genome, args.index)
    run = simulate(genome, lights, condition)
    frame = run.to_frame()
    if ext == ".csv":
        _atomic_write(args.out, lambda tmp: frame.to_csv(tmp, index=False, float_format="%.17g"))
    else:
        _atomic_write(args.out, lambda tmp: frame.to_parquet(tmp, index=False))
    n_lights = len(run.lights)
    _said(f"selfcause simulate: wrote {args.out} ({len(frame)} rows: {n_lights} light"
          f"{'s' if n_lights != 1 else ''} x {len(run.t)} samples, T = {condition.duration:g}, "
          f"{condition.interference} lam = {condition.lam:g})")


def cmd_evaluate(args) -> None:
    import json
    import math

    from .genome import load_population
    from .sim import Condition, evaluate

    condition = Condition(interference=args.interference, lam=args.lam, duration=args.duration, psi=args.psi)
    lights = _lights(args)
    _check_lights_distance(lights)
    population = load_population(args.population)
    fitness = evaluate(population, lights, condition)
    if not all(math.isfinite(float(f)) for f in fitness):
        raise UsageError("the fitness is not finite for these lights (too far away); nothing written")
    report = {"fitness": [float(f) for f in fitness], **condition.record(),
              "lights": "clock" if args.clock else [list(xy) for xy in lights],
              "population": os.path.abspath(args.population)}

    def write(tmp):
        with open(tmp, "w") as fh:
            json.dump(report, fh, indent=1, allow_nan=False)

    _atomic_write(args.out, write)
    n_lights = 12 if args.clock else len(lights)
    _said(f"selfcause evaluate: wrote {args.out} ({len(fitness)} genome{'s' if len(fitness) != 1 else ''} "
          f"x {n_lights} light{'s' if n_lights != 1 else ''}, T = {condition.duration:g}, "
          f"{condition.interference} lam = {condition.lam:g}; best {min(fitness):.4g})")


def _said(line: str) -> None:
    """What a command wrote, on stderr (stdout stays free for data)."""
    print(line, file=sys.stderr)


def cmd_serve(app_args: list[str]) -> None:
    """Hand over to app.py's own argument parser (--host, --port, ...)."""
    import importlib

    from .paths import source_checkout

    root = source_checkout()
    if root is None:  # an installed wheel carries app.py as selfcause/web/app.py
        module = importlib.import_module("selfcause.web.app")
    else:
        # Dash names a checkout's page modules after their folder relative to the app's folder.
        os.chdir(root)
        sys.path.insert(0, str(root))
        module = importlib.import_module("app")
    status = module.main(app_args, prog="selfcause serve")
    if status:
        raise SystemExit(status)


COMMANDS = {"simulate": cmd_simulate, "evaluate": cmd_evaluate}


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    command = "selfcause"
    try:
        if argv[:1] == ["serve"]:
            command = "selfcause serve"
            cmd_serve(argv[1:])
            return 0
        args = parser.parse_args(_join_negative_values(argv))
        if args.command is None:
            parser.print_help()
            return 2
        command = f"selfcause {args.command}"
        COMMANDS[args.command](args)
    except UsageError as exc:
        if command == "selfcause" and argv and argv[0] in parser._subparsers._group_actions[0].choices:
            command = f"selfcause {argv[0]}"
        print(f"{command}: error: {exc}", file=sys.stderr)
        return 2
    except (ValueError, OSError) as exc:  # GenomeFileError is a ValueError
        print(f"{command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except MemoryError:
        print(f"{command}: error: out of memory; ask for less (a shorter --duration, fewer lights "
              f"or a smaller population)", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{command}: interrupted", file=sys.stderr)
        return 130
    return 0


def _one_line(exc: BaseException) -> str:
    text = str(exc) or type(exc).__name__
    if isinstance(exc, OSError) and exc.filename and exc.strerror:
        text = f"{exc.filename}: {exc.strerror}"
    return " ".join(text.split())


if __name__ == "__main__":  # pragma: no cover
    # Through the package's module, so that the subcommands' `from .cli import UsageError` is the
    # class main() catches (run as __main__, this file would otherwise be a second copy of it).
    from selfcause.cli import main as _main

    sys.exit(_main())
