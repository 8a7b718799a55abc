"""Tests of selfcause.genomes.types: the genome and population types and their files."""

from __future__ import annotations

import json
import os
import pickle
import re
import stat
import sys

import numpy as np
import pytest

from selfcause.core.params import (
    BIAS_BOUNDS,
    INPUT_NEURONS,
    N_NEURONS,
    TAU_BOUNDS,
    WEIGHT_BOUNDS,
)
from selfcause.genomes.checks import GenomeFileError
from selfcause.genomes.files import (
    load_genome,
    load_population,
    parse_genome_text,
    parse_population_text,
    save_genome,
    save_population,
)
from selfcause.genomes.json_form import GENOME_FORMAT, POPULATION_FORMAT
from selfcause.genomes.types import Genome, Population

N = N_NEURONS


# --- helpers ----------------------------------------------------------------------


def genome_dict(seed: int = 0, **extra) -> dict:
    """A valid genome file's dict, random but fixed by ``seed``."""
    rng = np.random.default_rng(seed)
    weights = rng.uniform(*WEIGHT_BOUNDS, size=(N, N))
    weights[list(INPUT_NEURONS)] = 0.0
    d = {
        "format": GENOME_FORMAT,
        "tau": rng.uniform(*TAU_BOUNDS, size=N).tolist(),
        "bias": rng.uniform(*BIAS_BOUNDS, size=N).tolist(),
        "weights": weights.tolist(),
    }
    d.update(extra)
    return d


def population_dict(size: int = 3, seed: int = 0) -> dict:
    """A valid population file's dict with metadata, fixed by ``seed``."""
    rng = np.random.default_rng(seed)
    return {
        "format": POPULATION_FORMAT,
        "condition": "sigmoid",
        "seed": seed,
        "generation": 12,
        "fitness": rng.uniform(0, 10, size=size).tolist(),
        "genomes": [genome_dict(seed * 1000 + i, name=f"g{i}") for i in range(size)],
    }


def rejects(data, *fragments: str, source: str = "g.json", population: bool = False):
    """Parse ``data`` (a dict, or text) and check the one-line error it must raise."""
    text = data if isinstance(data, (str, bytes)) else json.dumps(data)
    parse = parse_population_text if population else parse_genome_text
    with pytest.raises(GenomeFileError) as info:
        parse(text, source)
    return check_message(info.value, source, *fragments)


def check_message(error: GenomeFileError, source: str | None, *fragments: str) -> str:
    message = str(error)
    assert "\n" not in message, message
    assert "\r" not in message, message
    if source is not None:
        assert message.startswith(f"{source}: "), message
    for fragment in fragments:
        assert fragment in message, message
    return message


def _set(d: dict, key: str, index: tuple[int, ...], value) -> dict:
    """``d`` with the element of ``d[key]`` at ``index`` set to ``value``."""
    target = d[key]
    for i in index[:-1]:
        target = target[i]
    target[index[-1]] = value
    return d


def bits(genome: Genome) -> tuple[bytes, bytes, bytes]:
    return genome.tau.tobytes(), genome.bias.tobytes(), genome.weights.tobytes()


# --- round trips ------------------------------------------------------------------


def test_genome_round_trip_is_exact(tmp_path):
    d = genome_dict(1, name="best", provenance={"run": 3}, fitness=0.25)
    # Values whose shortest decimal form is long, plus the exact bounds.
    d["tau"][0] = 0.1 + 0.2
    d["tau"][1] = TAU_BOUNDS[0]
    d["bias"][2] = -0.0
    d["bias"][3] = float(np.nextafter(BIAS_BOUNDS[1], 0.0))
    d["weights"][5][7] = 1 / 3
    original = Genome.from_json_dict(d)
    path = tmp_path / "g.json"
    save_genome(path, original)
    loaded = load_genome(path)
    assert loaded == original
    assert bits(loaded) == bits(original)
    assert loaded.name == "best"
    assert loaded.meta == {"provenance": {"run": 3}, "fitness": 0.25}
    assert loaded.to_json_dict() == d


def test_population_round_trip_is_exact(tmp_path):
    original = parse_population_text(json.dumps(population_dict(4, seed=2)))
    path = tmp_path / "pop.json"
    save_population(path, original)
    loaded = load_population(path)
    assert loaded == original
    assert [bits(g) for g in loaded] == [bits(g) for g in original]
    assert loaded.meta == original.meta
    assert loaded.meta["condition"] == "sigmoid"
    assert loaded.to_json_dict() == population_dict(4, seed=2)


def test_saved_file_is_strict_compact_json(tmp_path):
    path = tmp_path / "pop.json"
    save_population(path, parse_population_text(json.dumps(population_dict(2))))
    text = path.read_text(encoding="utf-8")

    def no_constants(name):
        raise AssertionError(f"non-standard JSON constant {name}")

    json.loads(text, parse_constant=no_constants)
    # One line per weight row, not one per number.
    assert len(text.splitlines()) < 2 * (N + 10) + 20


def test_arrays_are_read_only_float64():
    g = Genome.from_json_dict(genome_dict(3))
    for array, shape in ((g.tau, (N,)), (g.bias, (N,)), (g.weights, (N, N))):
        assert array.dtype == np.float64
        assert array.shape == shape
        assert not array.flags.writeable
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 1.0
    assert not pickle.loads(pickle.dumps(g)).weights.flags.writeable
    assert pickle.loads(pickle.dumps(g)) == g


def test_from_arrays_copies_its_input():
    d = genome_dict(4)
    tau = np.array(d["tau"])
    g = Genome.from_arrays(tau, d["bias"], d["weights"], name="x", meta={"k": 1})
    tau[0] = 99.0
    assert g.tau[0] == d["tau"][0]
    assert g.to_json_dict() == {**d, "name": "x", "k": 1}


def test_population_arrays_round_trip():
    pop = parse_population_text(json.dumps(population_dict(5, seed=7)))
    tau, bias, weights = pop.arrays()
    assert tau.shape == (5, N)
    assert bias.shape == (5, N)
    assert weights.shape == (5, N, N)
    for array in (tau, bias, weights):
        assert array.dtype == np.float64
        assert array.flags.c_contiguous
    again = Population.from_arrays(tau, bias, weights, meta=pop.meta, names=[g.name for g in pop])
    assert [bits(g) for g in again] == [bits(g) for g in pop]
    assert again.meta == pop.meta
    assert [g.name for g in again] == [f"g{i}" for i in range(5)]


def test_bytes_and_byte_order_mark_are_accepted():
    text = json.dumps(genome_dict(5))
    expected = parse_genome_text(text)
    assert parse_genome_text(text.encode("utf-8")) == expected
    assert parse_genome_text(b"\xef\xbb\xbf" + text.encode("utf-8")) == expected


# --- genome files and population files --------------------------------------------


def test_load_genome_from_genome_file(tmp_path):
    path = tmp_path / "g.json"
    path.write_text(json.dumps(genome_dict(6)), encoding="utf-8")
    assert load_genome(path) == Genome.from_json_dict(genome_dict(6))


def test_load_genome_from_population_file_picks_index(tmp_path):
    d = population_dict(3, seed=1)
    path = tmp_path / "pop.json"
    path.write_text(json.dumps(d), encoding="utf-8")
    assert load_genome(path) == Genome.from_json_dict(d["genomes"][0])
    assert load_genome(path, index=2) == Genome.from_json_dict(d["genomes"][2])
    assert load_genome(path, index=-1).name == "g2"


def test_load_population_from_population_file(tmp_path):
    d = population_dict(3, seed=1)
    path = tmp_path / "pop.json"
    path.write_text(json.dumps(d), encoding="utf-8")
    pop = load_population(path)
    assert len(pop) == 3
    assert pop.meta["fitness"] == d["fitness"]
    assert pop[1] == Genome.from_json_dict(d["genomes"][1])


def test_load_population_from_genome_file_is_a_population_of_one(tmp_path):
    path = tmp_path / "g.json"
    path.write_text(json.dumps(genome_dict(8)), encoding="utf-8")
    pop = load_population(path)
    assert len(pop) == 1
    assert pop[0] == Genome.from_json_dict(genome_dict(8))
    assert pop.meta == {}


# --- bad input: shapes and structure ----------------------------------------------


@pytest.mark.parametrize(
    ("key", "value", "fragment"),
    [
        ("tau", [1.0] * (N - 1), "got 9 values"),
        ("bias", [0.0] * (N + 1), "got 11 values"),
        ("tau", {"0": 1.0}, "got an object"),
        ("bias", 0.5, "got number 0.5"),
    ],
)
def test_wrong_shape_of_vector(key, value, fragment):
    rejects(genome_dict(0, **{key: value}), f"g.json: {key}: ", fragment)


@pytest.mark.parametrize(("rows", "cols"), [(N, N - 1), (N - 1, N), (N + 1, N)])
def test_wrong_shape_of_weights(rows, cols):
    d = genome_dict(0, weights=[[0.0] * cols for _ in range(rows)])
    rejects(d, f"g.json: weights: expected shape {N}x{N}, got {rows}x{cols}")


def test_weights_not_a_matrix():
    rejects(genome_dict(0, weights={"a": 1}), "weights: ", "got an object")
    rejects(genome_dict(0, weights=[]), "weights: ", "empty")
    d = genome_dict(0)
    d["weights"][4] = 1.0
    rejects(d, "weights[4]: ", "got number 1.0")


def test_ragged_weights():
    d = genome_dict(0)
    d["weights"][3] = d["weights"][3][:-1]
    rejects(d, "g.json: weights: ", "ragged", "row 3 has 9")


def test_population_member_error_names_the_member():
    d = population_dict(4)
    d["genomes"][3]["weights"] = [row[:-1] for row in d["genomes"][3]["weights"]]
    rejects(
        d,
        f"pop.json: genomes[3].weights: expected shape {N}x{N}, got {N}x{N - 1}",
        source="pop.json",
        population=True,
    )


def test_top_level_not_an_object():
    rejects("[1, 2, 3]", "expected a JSON object", "an array")


def test_deeply_nested_json_does_not_crash():
    rejects("[" * 100_000 + "]" * 100_000, "not valid JSON")
    rejects(
        json.dumps(genome_dict(0, provenance=[[[[[]]]]])).replace("[]", "[NaN]"),
        "provenance[0][0][0][0][0]: not a finite number (nan)",
    )


# --- bad input: values ------------------------------------------------------------


@pytest.mark.parametrize(("key", "index"), [("tau", (2,)), ("bias", (4,)), ("weights", (5, 7))])
@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity"])
def test_non_finite_values(key, index, literal):
    d = genome_dict(0)
    marker = 123.456
    target = d[key]
    for i in index[:-1]:
        target = target[i]
    target[index[-1]] = marker
    text = json.dumps(d).replace(repr(marker), literal)
    shown = {"NaN": "nan", "Infinity": "inf", "-Infinity": "-inf"}[literal]
    field = key + "".join(f"[{i}]" for i in index)
    rejects(text, f"g.json: {field}: not a finite number ({shown})")


def test_float_overflow_and_huge_integer_are_rejected():
    marker = 123.456
    text = json.dumps(_set(genome_dict(0), "bias", (0,), marker)).replace(repr(marker), "1e400")
    rejects(text, "g.json: bias[0]: not a finite number (inf)")
    rejects(_set(genome_dict(0), "tau", (1,), 10**400), "g.json: tau[1]: ", "is outside")


BOUND_CASES = [
    ("tau", (1,), TAU_BOUNDS),
    ("bias", (6,), BIAS_BOUNDS),
    ("weights", (8, 3), WEIGHT_BOUNDS),
]


@pytest.mark.parametrize(("key", "index", "bounds"), BOUND_CASES)
def test_values_at_the_bounds_are_accepted(key, index, bounds):
    for value in bounds:
        g = parse_genome_text(json.dumps(_set(genome_dict(0), key, index, value)))
        assert getattr(g, key)[index] == value


@pytest.mark.parametrize(("key", "index", "bounds"), BOUND_CASES)
@pytest.mark.parametrize("side", ["low", "high"])
def test_values_just_beyond_the_bounds_are_rejected(key, index, bounds, side):
    lo, hi = bounds
    value = float(np.nextafter(lo, -np.inf) if side == "low" else np.nextafter(hi, np.inf))
    field = key + "".join(f"[{i}]" for i in index)
    rejects(
        _set(genome_dict(0), key, index, value),
        f"g.json: {field}: {value!r} is outside [{lo!r}, {hi!r}]",
    )


def test_zero_tau_is_rejected():
    rejects(
        _set(genome_dict(0), "tau", (2,), 0.0),
        "g.json: tau[2]: 0.0 is outside [0.01, 3.0]",
    )


@pytest.mark.parametrize("row", INPUT_NEURONS)
def test_nonzero_input_row_is_rejected(row):
    d = _set(genome_dict(0), "weights", (row, 4), 0.5)
    message = rejects(
        d,
        f"g.json: weights[{row}]: row {row} is an input neuron's incoming weights and must be all zero",
    )
    assert "0.5" in message


def test_input_self_weight_counts_too():
    rejects(
        _set(genome_dict(0), "weights", (1, 1), -1.0),
        "weights[1]: ",
        "must be all zero",
    )


@pytest.mark.parametrize(
    ("value", "shown"),
    [
        ("1.5", "string '1.5'"),
        (True, "true"),
        (None, "null"),
        ([1.0], "an array"),
        ({"v": 1.0}, "an object"),
    ],
)
def test_non_number_value(value, shown):
    rejects(
        _set(genome_dict(0), "tau", (3,), value),
        "g.json: tau[3]: expected a number, got " + shown,
    )


def test_name_must_be_a_string():
    rejects(genome_dict(0, name=7), "g.json: name: ", "number 7")


def test_non_finite_metadata_is_rejected():
    text = json.dumps(population_dict(2)).replace('"generation": 12', '"generation": NaN')
    rejects(
        text,
        "pop.json: generation: not a finite number (nan)",
        source="pop.json",
        population=True,
    )


# --- bad input: format, fields, metadata ------------------------------------------


def test_wrong_format_tag():
    rejects(
        genome_dict(0, format="foo/2"),
        "g.json: format: expected 'selfcause.genome/1' or 'selfcause.population/1', got 'foo/2'",
    )


def test_format_tag_not_a_string():
    rejects(genome_dict(0, format=2), "g.json: format: ", "got number 2")


def test_member_with_wrong_format_tag():
    d = population_dict(2)
    d["genomes"][1]["format"] = POPULATION_FORMAT
    rejects(d, "pop.json: genomes[1].format: expected 'selfcause.genome/1'",
            source="pop.json", population=True)


def test_missing_format():
    d = genome_dict(0)
    del d["format"]
    rejects(d, "g.json: missing field 'format'")


def test_truncated_json():
    text = json.dumps(genome_dict(0))
    rejects(text[: len(text) // 2], "g.json: not valid JSON (truncated?): ", "line 1 column")


def test_invalid_json_in_the_middle():
    rejects('{"format": x}', "g.json: not valid JSON: Expecting value at line 1 column 12")


def test_empty_text():
    rejects("", "g.json: not valid JSON (empty)")


@pytest.mark.parametrize("key", ["tau", "bias", "weights"])
def test_missing_field(key):
    d = genome_dict(0)
    del d[key]
    rejects(d, f"g.json: missing field '{key}'")


def test_missing_field_in_member():
    d = population_dict(2)
    del d["genomes"][0]["tau"]
    rejects(d, "pop.json: genomes[0]: missing field 'tau'", source="pop.json", population=True)


def test_missing_genomes():
    d = population_dict(2)
    del d["genomes"]
    rejects(d, "pop.json: missing field 'genomes'", source="pop.json", population=True)


@pytest.mark.parametrize(
    ("fitness", "fragment"),
    [
        (
            [1.0, 2.0],
            "fitness: expected a list of 3 numbers (one per genome), got 2 values",
        ),
        ([1.0, 2.0, 3.0, 4.0], "fitness: expected a list of 3 numbers"),
        (1.5, "fitness: expected a list of 3 numbers (one per genome), got number 1.5"),
        ({"0": 1.0}, "fitness: expected a list"),
        ([1.0, "2", 3.0], "fitness[1]: expected a number, got string '2'"),
        ([1.0, 2.0, None], "fitness[2]: expected a number, got null"),
        ([1.0, True, 3.0], "fitness[1]: expected a number, got true"),
    ],
)
def test_bad_fitness_list(fitness, fragment):
    d = population_dict(3)
    d["fitness"] = fitness
    rejects(d, "pop.json: " + fragment, source="pop.json", population=True)


def test_non_finite_fitness():
    text = json.dumps(population_dict(3)).replace('"fitness": [', '"fitness": [Infinity, ', 1)
    d = json.loads(text)
    d["fitness"].pop()
    rejects(
        json.dumps(d),
        "pop.json: fitness[0]: not a finite number (inf)",
        source="pop.json",
        population=True,
    )


@pytest.mark.parametrize("index", [3, 99, -4])
def test_index_out_of_range(tmp_path, index):
    path = tmp_path / "pop.json"
    path.write_text(json.dumps(population_dict(3)), encoding="utf-8")
    with pytest.raises(GenomeFileError) as info:
        load_genome(path, index=index)
    check_message(
        info.value,
        str(path),
        f"index: {index} is out of range",
        "population of 3 genomes",
    )


def test_index_into_genome_file(tmp_path):
    path = tmp_path / "g.json"
    path.write_text(json.dumps(genome_dict(0)), encoding="utf-8")
    with pytest.raises(GenomeFileError) as info:
        load_genome(path, index=1)
    check_message(info.value, str(path), "index: 1 is out of range", "population of 1 genome")


@pytest.mark.parametrize("index", ["0", 1.0, True, None])
def test_index_not_an_integer(index):
    with pytest.raises(GenomeFileError) as info:
        parse_genome_text(json.dumps(population_dict(2)), "pop.json", index=index)
    check_message(info.value, "pop.json", "index: expected an integer")


def test_empty_genomes_list():
    d = population_dict(2)
    d["genomes"] = []
    d.pop("fitness")
    rejects(
        d,
        "pop.json: genomes: a population needs at least one genome",
        source="pop.json",
        population=True,
    )


def test_genomes_not_a_list():
    d = population_dict(2)
    d["genomes"] = {"0": d["genomes"][0]}
    rejects(
        d,
        "pop.json: genomes: expected a list of genomes, got an object",
        source="pop.json",
        population=True,
    )
    d["genomes"] = [[1, 2]]
    rejects(
        d,
        "pop.json: genomes[0]: expected a JSON object, got an array",
        source="pop.json",
        population=True,
    )


# --- bad input: files and bytes ---------------------------------------------------


def test_file_not_found(tmp_path):
    path = tmp_path / "missing.json"
    for load in (load_genome, load_population):
        with pytest.raises(GenomeFileError) as info:
            load(path)
        check_message(info.value, str(path), "file not found")


def test_directory_is_not_a_file(tmp_path):
    with pytest.raises(GenomeFileError) as info:
        load_genome(tmp_path)
    check_message(info.value, str(tmp_path), "directory")


def test_non_utf8_bytes(tmp_path):
    data = json.dumps(genome_dict(0)).encode("utf-8").replace(b'"tau"', b'"t\xffu"')
    rejects(data, "g.json: not valid UTF-8 text (byte 0xff at offset")
    path = tmp_path / "bad.json"
    path.write_bytes(data)
    with pytest.raises(GenomeFileError) as info:
        load_population(path)
    check_message(info.value, str(path), "not valid UTF-8")


def test_upload_source_default():
    with pytest.raises(GenomeFileError) as info:
        parse_genome_text("{")
    check_message(info.value, "<upload>", "not valid JSON (truncated?)")


def test_text_of_wrong_type():
    with pytest.raises(GenomeFileError) as info:
        parse_population_text(12, "x")  # type: ignore[arg-type]
    check_message(info.value, "x", "expected text or bytes")


# --- bad input: in memory ---------------------------------------------------------


def test_from_arrays_validates():
    d = genome_dict(0)
    with pytest.raises(GenomeFileError) as info:
        Genome.from_arrays(d["tau"][:-1], d["bias"], d["weights"])
    check_message(info.value, None, "tau: expected shape 10, got 9")
    with pytest.raises(GenomeFileError) as info:
        Genome.from_arrays(d["tau"], [True] * N, d["weights"])
    check_message(info.value, None, "bias: ", "dtype bool")
    with pytest.raises(GenomeFileError) as info:
        Genome.from_arrays(d["tau"], d["bias"], d["weights"][:3] + [[1.0]] * 7)
    check_message(info.value, None, "weights: ", "ragged")
    bad_bias = np.array(d["bias"])
    bad_bias[4] = np.nan
    with pytest.raises(GenomeFileError) as info:
        Genome.from_arrays(d["tau"], bad_bias, d["weights"])
    check_message(info.value, None, "bias[4]: not a finite number (nan)")


def test_direct_construction_validates():
    d = genome_dict(0)
    with pytest.raises(GenomeFileError) as info:
        Genome(np.array(d["tau"]) * 0, d["bias"], d["weights"])
    check_message(info.value, None, "tau[0]: 0.0 is outside [0.01, 3.0]")


def test_validate_false_skips_value_checks_only():
    d = genome_dict(0)
    g = Genome.from_arrays(np.zeros(N), d["bias"], d["weights"], validate=False)
    assert not g.tau.any()
    assert not g.tau.flags.writeable
    with pytest.raises(GenomeFileError):
        Genome.from_arrays(np.zeros(N + 1), d["bias"], d["weights"], validate=False)


def test_reserved_meta_key_is_rejected():
    d = genome_dict(0)
    with pytest.raises(GenomeFileError) as info:
        Genome.from_arrays(d["tau"], d["bias"], d["weights"], meta={"tau": 1})
    check_message(info.value, None, "meta: key 'tau' is reserved")


def test_population_from_arrays_names_the_member():
    pop = parse_population_text(json.dumps(population_dict(3)))
    tau, bias, weights = pop.arrays()
    weights[2, 0, 5] = 0.1
    with pytest.raises(GenomeFileError) as info:
        Population.from_arrays(tau, bias, weights)
    check_message(info.value, None, "genomes[2].weights[0]: row 0 is an input neuron's")
    with pytest.raises(GenomeFileError) as info:
        Population.from_arrays(tau, bias[:2], pop.arrays()[2])
    check_message(info.value, None, "bias: has 2 genomes but tau has 3")


def test_population_meta_checks():
    g = Genome.from_json_dict(genome_dict(0))
    with pytest.raises(GenomeFileError) as info:
        Population((), {})
    check_message(info.value, None, "genomes: ", "at least one genome")
    with pytest.raises(GenomeFileError) as info:
        Population((g, g), {"fitness": [1.0]})
    check_message(info.value, None, "fitness: ", "2 numbers")
    pop = Population([g, g], {"fitness": np.array([1.0, 2.0])})
    assert pop.meta["fitness"] == [1.0, 2.0]
    assert isinstance(pop.genomes, tuple)


# --- failed saves -----------------------------------------------------------------


def _good_file(tmp_path):
    path = tmp_path / "g.json"
    save_genome(path, Genome.from_json_dict(genome_dict(0)))
    return path, path.read_bytes()


def test_unserialisable_metadata_leaves_existing_file(tmp_path):
    path, before = _good_file(tmp_path)
    d = genome_dict(1)
    bad = Genome.from_arrays(d["tau"], d["bias"], d["weights"], meta={"provenance": {"made_by": object()}})
    with pytest.raises(GenomeFileError) as info:
        save_genome(path, bad)
    check_message(info.value, str(path), "provenance.made_by: cannot be written as JSON")
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["g.json"]


def test_nan_metadata_is_not_written(tmp_path):
    path, before = _good_file(tmp_path)
    g = Genome.from_json_dict(genome_dict(1))
    bad = Genome.from_arrays(g.tau, g.bias, g.weights, meta={"fitness": float("nan")})
    with pytest.raises(GenomeFileError) as info:
        save_genome(path, bad)
    check_message(info.value, str(path), "fitness: cannot be written as JSON")
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["g.json"]


def test_numpy_metadata_is_written_as_plain_json(tmp_path):
    g = Genome.from_json_dict(genome_dict(1))
    meta = {"seed": np.int64(7), "scores": np.array([0.5, 1.5])}
    path = tmp_path / "g.json"
    save_genome(path, Genome.from_arrays(g.tau, g.bias, g.weights, meta=meta))
    assert load_genome(path).meta == {"seed": 7, "scores": [0.5, 1.5]}


def test_saving_wrong_type(tmp_path):
    path, before = _good_file(tmp_path)
    with pytest.raises(GenomeFileError) as info:
        save_genome(path, object())  # type: ignore[arg-type]
    check_message(info.value, str(path), "expected a Genome")
    with pytest.raises(GenomeFileError):
        save_population(path, Genome.from_json_dict(genome_dict(0)))  # type: ignore[arg-type]
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["g.json"]


def test_save_into_missing_directory(tmp_path):
    path = tmp_path / "no" / "such" / "g.json"
    with pytest.raises(GenomeFileError) as info:
        save_genome(path, Genome.from_json_dict(genome_dict(0)))
    check_message(info.value, str(path), "does not exist")
    assert [p.name for p in tmp_path.iterdir()] == []


@pytest.mark.parametrize("step", ["fsync", "replace"])
def test_failure_while_writing_leaves_no_temporary_file(tmp_path, monkeypatch, step):
    path, before = _good_file(tmp_path)

    def fail(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, step, fail)
    with pytest.raises(GenomeFileError) as info:
        save_population(path, parse_population_text(json.dumps(population_dict(2))))
    monkeypatch.undo()
    check_message(info.value, str(path), "cannot write: No space left on device")
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["g.json"]


def test_interrupted_write_leaves_no_temporary_file(tmp_path, monkeypatch):
    path, before = _good_file(tmp_path)

    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", interrupt)
    with pytest.raises(KeyboardInterrupt):
        save_genome(path, Genome.from_json_dict(genome_dict(2)))
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["g.json"]


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX permissions")
def test_saved_file_mode(tmp_path):
    path, _ = _good_file(tmp_path)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644
    path.chmod(0o600)
    save_genome(path, Genome.from_json_dict(genome_dict(3)))
    assert stat.S_IMODE(path.stat().st_mode) == 0o600


def test_error_is_a_value_error_and_pickles():
    with pytest.raises(ValueError, match=re.escape("g.json: missing field 'format'")):
        parse_genome_text("{}", "g.json")
    error = GenomeFileError("bad", "tau[1]", "g.json")
    again = pickle.loads(pickle.dumps(error))
    assert str(again) == str(error) == "g.json: tau[1]: bad"
    assert (again.source, again.field, again.detail) == ("g.json", "tau[1]", "bad")
