"""How the pages number neurons: as the paper does, 1..10, wherever people read them.

The files and the code keep the index i = 0..9 of the paper's neuron i + 1 (genome JSON arrays, the
trajectory columns n0..n9, ``neuron:I`` lesions). So the pages' controls hold the index, every word,
label and table shows the paper's number, and the URL spells the paper's number under
:data:`NEURON_KEY`; an older URL's ``neuron=I`` (an index) is still read.
"""

from __future__ import annotations

from selfcause.core.params import NEURON_ROLES

NEURON_KEY = "clamp_neuron"
"""The URL key of the clamped neuron, numbered as the paper and the pages number it: 1..10."""
OLD_NEURON_KEY = "neuron"
"""The URL key it had before, whose value is the files' index 0..9 (neuron 1 is 0): read, never written."""


def _neuron_number(value, lo: int, hi: int, expected: str) -> int | None:
    """``value`` as a whole number lo..hi, or None for none ('' or 'none'); else a ValueError that says
    what was ``expected`` and what came."""
    if value is None or str(value) in ("", "none"):
        return None
    try:
        neuron = int(str(value))
    except ValueError:
        neuron = None
    if neuron is None or not lo <= neuron <= hi:
        raise ValueError(f"{expected}, got {str(value)[:40]!r}")
    return neuron


def check_neuron(value) -> int | None:
    """A neuron's index 0..9 (the picker's value, and the old URL key ``neuron``; the paper's neuron
    index + 1), or None for 'no neuron lesion' ('' or 'none')."""
    return _neuron_number(value, 0, 9, "neuron: expected a neuron index 0..9 (the files' numbering: the "
                                       "paper's neuron 1 is 0) or none")


def check_paper_neuron(value) -> int | None:
    """The index 0..9 of the paper's neuron 1..10 (the URL key :data:`NEURON_KEY`), or None for 'none'."""
    neuron = _neuron_number(value, 1, 10, f"{NEURON_KEY}: expected a neuron 1..10 or none")
    return None if neuron is None else neuron - 1


def neuron_words(index: int) -> str:
    """``neuron 4``: a neuron as the pages name it, the paper's number (index + 1)."""
    return f"neuron {index + 1}"


NEURON_OPTIONS = [{"label": "none", "value": "none"}] + [
    {"label": f"{i + 1} ({NEURON_ROLES.get(i, 'interneuron')})", "value": str(i)} for i in range(10)]
"""The neuron picker's choices: none, or a neuron by the paper's number and its role (the value is its
index, as lesions take it)."""
