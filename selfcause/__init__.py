"""selfcause: the model of Garner & Egbert (2022), "Embodiment enables
non-predictive ways of coping with self-caused sensory stimuli".

A two-wheeled light-seeking robot steered by a 10-neuron CTRNN, whose own
motors leak into its light sensors through an interference function ψ(m)
weighted by λ. The names below are imported on first use, so that
`import selfcause` (and the `selfcause --help` command) stays quick.
"""

from __future__ import annotations

import importlib

from selfcause.core.version import __version__  # noqa: F401 (selfcause.__version__)

_EXPORTS = {
    "Genome": "genomes.types", "Population": "genomes.types", "GenomeFileError": "genomes.checks",
    "load_genome": "genomes.files", "load_population": "genomes.files",
    "save_genome": "genomes.files", "save_population": "genomes.files",
    "Condition": "model.sim", "Probe": "model.sim", "Trajectories": "model.sim",
    "simulate": "notebook", "evaluate": "model.sim", "fitness_table": "model.sim", "warm_up": "model.sim",
    "clock_lights": "model.lights", "square_lights": "model.lights",
    "ModelParams": "core.params", "DEFAULT_PARAMS": "core.params",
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
