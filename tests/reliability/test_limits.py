"""Resource limits checked before allocation, overridable; special files refused unopened;
``frequency_response`` in chunks of frequency (same numbers, bounded memory)."""

from __future__ import annotations

import json
import os
import signal
import tracemalloc
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import sbcore.response as response
from sbcore import limits
from sbcore.cli import main
from sbcore.errors import InputError, ModelError, RecordingError
from sbcore.modelfile import damper_from_dict, load_damper
from sbcore.recordings import load_recording

ROOT = Path(__file__).resolve().parents[2]
SAMPLE = ROOT / "sample_data" / "sample_half_model.json"


@pytest.fixture
def alarm():
    """Fail instead of hanging: a SIGALRM after 10 s raises in the test."""
    def ring(signum, frame):
        raise TimeoutError("hung")

    old = signal.signal(signal.SIGALRM, ring)
    signal.alarm(10)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, old)


def _model_with_elements(n: int) -> dict:
    data = json.loads(SAMPLE.read_text())
    data["arms"][0]["cable"]["elements"] = n
    return data


def test_element_limit_refuses_before_assembly_and_can_be_raised(monkeypatch):
    with pytest.raises(ModelError, match="elements 10000 exceeds the limit of 1000 .*"
                                         "SBCORE_MAX_ELEMENTS"):
        damper_from_dict(_model_with_elements(10000))
    with pytest.raises(ModelError, match="exceeds the limit"):
        damper_from_dict(_model_with_elements(10**400))
    monkeypatch.setenv("SBCORE_MAX_ELEMENTS", "20000")
    assert damper_from_dict(_model_with_elements(10000)).arms[0].cable.elements == 10000
    monkeypatch.delenv("SBCORE_MAX_ELEMENTS")
    with limits.override(elements=5):
        with pytest.raises(ModelError, match="limit of 5"):
            damper_from_dict(_model_with_elements(8))
    assert limits.current().elements == 1000
    monkeypatch.setenv("SBCORE_MAX_ELEMENTS", "many")
    with pytest.raises(InputError, match="SBCORE_MAX_ELEMENTS"):
        limits.current()


def test_population_generations_and_points_limits_on_the_command_line(capsys, tmp_path):
    data = str(ROOT / "sample_data" / "cam_0p5mm.csv")
    out = str(tmp_path / "r.json")
    assert main(["fit", str(SAMPLE), data, "--out", out, "--population", "1000000"]) == 2
    assert "--population 1000000 exceeds the limit of 20000" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:  # argparse: not an integer
        main(["fit", str(SAMPLE), data, "--out", out, "--generations", "10**12"])
    assert exit_info.value.code == 2
    capsys.readouterr()
    assert main(["fit", str(SAMPLE), data, "--out", out, "--generations", "1000000000"]) == 2
    assert "SBCORE_MAX_GENERATIONS" in capsys.readouterr().err
    assert main(["response", str(SAMPLE), "--points", "10000000", "--out",
                 str(tmp_path / "r.csv")]) == 2
    assert "SBCORE_MAX_FREQUENCY_POINTS" in capsys.readouterr().err
    for bad in (["--f-max", "inf"], ["--f-min", "nan"], ["--f-max", "1e308"],
                ["--f-min", "1e-320"]):
        assert main(["response", str(SAMPLE), *bad]) == 2
        assert capsys.readouterr().err.count("\n") == 1


def test_population_and_generation_limits_hold_for_library_callers():
    """``GeneticSolver`` refuses before allocating anything, whoever calls it."""
    from sbcore.fitting.ga import GeneticSolver

    def cost(pop):
        raise AssertionError("must not be evaluated")

    with pytest.raises(InputError, match="population 10000000 exceeds the limit of 20000"):
        GeneticSolver(cost, [(0.0, 1.0)], population=10_000_000)
    with pytest.raises(InputError, match="SBCORE_MAX_GENERATIONS"):
        GeneticSolver(cost, [(0.0, 1.0)], generations=10**9)
    with limits.override(population=50_000):
        assert GeneticSolver(cost, [(0.0, 1.0)], population=30_000).population_size == 30_000


def test_file_size_limit_is_checked_from_the_size(tmp_path, monkeypatch):
    huge = tmp_path / "huge.csv"
    with huge.open("wb") as fh:
        fh.truncate(3 << 30)  # holes: reading it would take 3 GiB
    with pytest.raises(RecordingError, match="3072.0 MiB exceeds the limit of 256 MiB"):
        load_recording(huge)
    model = tmp_path / "huge.json"
    with model.open("wb") as fh:
        fh.truncate(17 << 20)
    with pytest.raises(ModelError, match="SBCORE_MAX_MODEL_FILE_MIB"):
        load_damper(model)
    monkeypatch.setenv("SBCORE_MAX_FILE_MIB", "0.000001")
    with pytest.raises(RecordingError, match="exceeds the limit"):
        load_recording(ROOT / "sample_data" / "cam_0p5mm.csv")


@pytest.mark.parametrize("suffix", [".csv", ".json", ".tdms", ".uff", ""])
def test_fifos_are_refused_without_opening_them(tmp_path, suffix, alarm):
    fifo = tmp_path / f"pipe{suffix}"
    os.mkfifo(fifo)
    loader = load_damper if suffix == ".json" else load_recording
    with pytest.raises(InputError, match="FIFO"):
        loader(fifo)
    folder = tmp_path / "steps"
    folder.mkdir()
    os.mkfifo(folder / "a.csv")
    with pytest.raises(RecordingError, match="FIFO"):
        load_recording(folder)


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom", "/dev/null"])
def test_devices_are_refused(device, alarm):
    for loader in (load_recording, load_damper):
        with pytest.raises(InputError, match="character device"):
            loader(device)


def _many_element_model():
    data = _model_with_elements(50)
    data["arms"].append({**data["arms"][0], "name": "small", "side": "left"})
    data["clamp"]["rotational_stiffness_Nm_per_rad"] = 40.0
    return damper_from_dict(data)


def test_chunked_response_equals_one_block(monkeypatch):
    damper = _many_element_model()
    f = np.linspace(3.0, 300.0, 301)
    whole = response.frequency_response(damper, f)
    small = load_damper(SAMPLE)  # the direct solve is O(n^3) per frequency: a small model
    direct = response.frequency_response(small, f[:20], method="direct")
    variants = [damper, replace(damper, name="copy")]
    pop = response.population_response(variants, f)
    monkeypatch.setattr(response, "CHUNK_ELEMENTS", 2000)  # ~10 frequencies per chunk
    chunked = response.frequency_response(damper, f)
    for name in whole.acceleration:
        np.testing.assert_array_equal(chunked.acceleration[name], whole.acceleration[name])
    np.testing.assert_array_equal(chunked.force, whole.force)
    np.testing.assert_array_equal(chunked.clamp_rotation, whole.clamp_rotation)
    direct_chunked = response.frequency_response(small, f[:20], method="direct")
    np.testing.assert_allclose(direct_chunked.force, direct.force, rtol=1e-12)
    pop_chunked = response.population_response(variants, f)
    np.testing.assert_array_equal(pop_chunked.force, pop.force)
    names = ["large.bending_stiffness_Nm2"]
    fast = response.population_response_for(damper, names, [[1.5], [2.5]], f)
    np.testing.assert_array_equal(fast.force[0], response.population_response_for(
        damper, names, [[1.5]], f).force[0])


def test_response_memory_is_bounded_by_the_chunk_not_the_frequencies(monkeypatch):
    """Peak memory of frequency_response: the output (n x channels) plus a chunk, not
    n x modes as one block would need."""
    damper = _many_element_model()
    modes = response.arm_block(damper, 0).eig_unit.size
    n = 40_000
    f = np.linspace(3.0, 300.0, n)
    monkeypatch.setattr(response, "CHUNK_ELEMENTS", 1 << 16)
    tracemalloc.start()
    r = response.frequency_response(damper, f)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    output = 16 * n * (len(r.acceleration) + 2)
    one_block = 16 * n * modes  # a single (n, modes) complex array
    assert modes >= 90
    assert peak < 3 * output + 40 * 16 * (1 << 16)
    assert peak < one_block / 3
