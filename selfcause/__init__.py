"""selfcause: the model of Garner & Egbert (2022), "Embodiment enables
non-predictive ways of coping with self-caused sensory stimuli".

A two-wheeled light-seeking robot steered by a 10-neuron CTRNN, whose own
motors leak into its light sensors through an interference function ψ(m)
weighted by λ. The names below are imported on first use, so that
`import selfcause` (and the `selfcause --help` command) stays quick.
"""

from __future__ import annotations

import importlib

from .version import __version__  # noqa: F401 (selfcause.__version__)

_EXPORTS = {
    "Genome": "genome", "Population": "genome", "GenomeFileError": "genome_checks",
    "load_genome": "genome_files", "load_population": "genome_files",
    "save_genome": "genome_files", "save_population": "genome_files",
    "Condition": "sim", "Probe": "sim", "Trajectories": "sim",
    "simulate": "notebook", "evaluate": "sim", "fitness_table": "sim", "warm_up": "sim",
    "clock_lights": "lights", "square_lights": "lights",
    "ModelParams": "params", "DEFAULT_PARAMS": "params",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'selfcause' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))
