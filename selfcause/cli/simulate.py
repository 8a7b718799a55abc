"""The `selfcause simulate` command: every recorded variable of one genome's runs to CSV or Parquet.

    selfcause simulate --genome FILE [--index I] (--light X,Y ... | --clock) --interference KIND
                       --lam L --duration T [--lesion ...] [--replay ...] [--probe ...] [--no-light]
                       --out FILE.csv|FILE.parquet
"""

from __future__ import annotations

from pathlib import Path

from .common import UsageError, add_command, add_lights_and_condition_args, atomic_write, lights, said

LESION_CHOICES = ("interference-left", "interference-right", "environment-left", "environment-right")
_BYTES_PER_VALUE = 8 * 3
"""A simulate's table costs about three float64 copies per value: the run, the frame, the writer's."""


def register(sub) -> None:
    sim = add_command(sub, "simulate", cmd_simulate, "record trajectories of one genome to CSV or Parquet")
    sim.add_argument("--genome", required=True, metavar="FILE",
                     help="a genome file (selfcause.genome/1) or a population file (selfcause.population/1)")
    sim.add_argument("--index", type=int, default=0, metavar="I",
                     help="which member of a population file (default 0, the first)")
    add_lights_and_condition_args(sim)
    sim.add_argument("--lesion", action="append", default=[], metavar="LESION",
                     help="switch off one side's interference or environment: "
                          + ", ".join(LESION_CHOICES) + "; or clamp neuron I's output sigma(y + beta), "
                          "I the index 0..9 as in the files (the paper's neuron I+1; columns n0..n9): "
                          "neuron:I=mean (its mean over the intact run), neuron:I=VALUE (0..1), "
                          "optionally @T to clamp from time T on (repeatable, any combination)")
    sim.add_argument("--replay", action="append", default=[],
                     metavar="SIDE,own|yoked:LIGHT|delayed:DT|mean|constant:V",
                     help="take that sensor's psi(t) from a recording of the run without replays: own "
                          "(the same light's), yoked:LIGHT (light LIGHT's; yoked:+K the light K places "
                          "further on), delayed:DT (its own, DT time units late), mean (its own mean "
                          "over the trial, held constant), or the constant V in [0, 1]; once per side")
    sim.add_argument("--probe", action="append", default=[], metavar="SIDE,KIND,ONSET,DURATION,AMPLITUDE",
                     help="add a probe stimulus to a sensor, e.g. right,spike-and-plateau,8,0.5,1; "
                          "KIND is spike, plateau, spike-and-plateau or square (repeatable)")
    sim.add_argument("--no-light", action="store_true",
                     help="remove the light: the sensors see only probes and interference")
    sim.add_argument("--out", required=True, metavar="FILE.csv|FILE.parquet",
                     help="output table; the extension picks the format")


def _memory_available() -> int | None:
    """Bytes this process can still allocate: the system's available memory, or the address-space
    limit (ulimit -v) less what is mapped already, whichever is smaller (None if unknown)."""
    import resource

    found = []
    try:
        with Path("/proc/meminfo").open() as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    found.append(int(line.split()[1]) * 1024)
        soft, _hard = resource.getrlimit(resource.RLIMIT_AS)
        if soft != resource.RLIM_INFINITY:
            with Path("/proc/self/status").open() as fh:
                for line in fh:
                    if line.startswith("VmSize:"):
                        found.append(soft - int(line.split()[1]) * 1024)
    except (OSError, ValueError):
        pass
    return min(found) if found else None


def _check_memory(n_lights: int, duration: float, columns: int = 27) -> None:
    from selfcause.core.params import DT

    samples = round(duration / DT) + 1
    need = n_lights * samples * columns * _BYTES_PER_VALUE
    available = _memory_available()
    if available is not None and need > available:
        raise UsageError(f"--duration {duration:g} on {n_lights} light(s) needs about {need / 2**30:.1f} GB "
                         f"of memory, more than the {max(available, 0) / 2**30:.1f} GB available; "
                         f"ask for a shorter --duration or fewer lights")


def cmd_simulate(args) -> None:
    """Run one genome on one or more lights and write every recorded variable (one row per light and time
    sample) to a CSV or Parquet file."""
    from selfcause.genomes.files import load_genome
    from selfcause.model.sim import Condition, Probe, Replay, simulate

    ext = Path(args.out).suffix.lower()
    if ext not in (".csv", ".parquet"):
        raise UsageError(f"--out: expected a .csv or .parquet file, got {args.out!r}")
    condition = Condition(interference=args.interference, lam=args.lam, duration=args.duration, psi=args.psi,
                          lesions=frozenset(args.lesion), probes=tuple(Probe.parse(p) for p in args.probe),
                          light_on=not args.no_light, replays=tuple(Replay.parse(r) for r in args.replay))
    where = lights(args)
    _check_memory(12 if where == "clock" else len(where), condition.duration)
    genome = load_genome(args.genome, args.index)
    run = simulate(genome, where, condition)
    frame = run.to_frame()
    if ext == ".csv":
        # floats as their shortest repr that reads back exactly (0.07, not 0.070000000000000007)
        atomic_write(args.out, lambda tmp: frame.to_csv(tmp, index=False))
    else:
        atomic_write(args.out, lambda tmp: frame.to_parquet(tmp, index=False))
    n_lights = len(run.lights)
    said(f"selfcause simulate: wrote {args.out} ({len(frame)} rows: {n_lights} light"
         f"{'s' if n_lights != 1 else ''} x {len(run.t)} samples, T = {condition.duration:g}, "
         f"{condition.interference} lam = {condition.lam:g})")
