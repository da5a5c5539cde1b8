"""Tolerance studies: closed-form scaling of the natural frequencies, the figures against
an independent per-sample computation, reproducibility whatever the split, statistics of
the draws, the files and pictures, and bad input."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from sbcore.batch.distributions import Distribution, parse_variation
from sbcore.batch.study import StudySettings, peak, run_study
from sbcore.batch.study_report import write_study
from sbcore.cli import main
from sbcore.errors import InputError
from sbcore.modelfile import load_damper
from sbcore.parameters import with_parameters
from sbcore.response import dissipated_power, frequency_response, natural_frequencies

from .campaign import SAMPLE

HALF = load_damper(SAMPLE / "sample_half_model.json")
FULL = load_damper(SAMPLE / "sample_damper.json")
EI = "large.bending_stiffness_Nm2"


def test_natural_frequencies_scale_with_the_root_of_the_bending_stiffness(cluster):
    # a rigid clamp and one arm: K is proportional to EI, so every f_n ~ sqrt(EI)
    settings = StudySettings(100, seed=5, modes=3, chunk=30,
                             frequency_hz=np.linspace(5, 80, 151))
    r = run_study(HALF, [parse_variation(f"{EI}=uniform(1.2,2.6)")], settings,
                  scheduler=cluster.scheduler_address)
    ei0 = HALF.arms[0].cable.bending_stiffness_Nm2
    f0 = natural_frequencies(HALF)[:3]
    expected = f0[None] * np.sqrt(r.values[:, :1] / ei0)
    np.testing.assert_allclose(r.figures.natural_frequency_hz, expected, rtol=1e-9)
    assert r.values.min() >= 1.2 and r.values.max() < 2.6


def test_figures_equal_an_independent_per_sample_computation(cluster):
    variations = [parse_variation("large.mass_kg=normal(0.80,0.02)"),
                  parse_variation(f"{EI}=triangular(1.6,1.8,2.2)"),
                  parse_variation("small.eta_i_rad_s=lognormal(5.0,0.2)")]
    settings = StudySettings(24, seed=11, velocities_m_s=(0.05, 0.1), chunk=9)
    r = run_study(FULL, variations, settings, scheduler=cluster.scheduler_address)
    f = settings.frequency_hz
    for p in (0, 23):
        d = with_parameters(FULL, dict(zip(r.names, r.values[p], strict=True)))
        np.testing.assert_allclose(r.figures.natural_frequency_hz[p], natural_frequencies(d)[:4],
                                   rtol=1e-10)  # the assembled eigenproblem, not the arms'
        resp = frequency_response(d, f, method="direct")  # the assembled solve, not modal
        for s in ("acc1", "acc2"):
            np.testing.assert_allclose(r.figures.transmissibility[s][p],
                                       np.abs(resp.acceleration[s]), rtol=2e-6)
        for i, v in enumerate(settings.velocities_m_s):
            a0 = 2 * np.pi * f * v  # base acceleration amplitude at clamp velocity v
            np.testing.assert_allclose(r.figures.power_W[p, i], dissipated_power(resp, a0),
                                       rtol=2e-6)
        # the refined peak against a fine direct solve around it
        for s in ("acc1", "acc2"):
            f_pk = r.figures.peak_transmissibility_hz[s][p]
            fine = np.linspace(f_pk - 0.3, f_pk + 0.3, 1201)
            t = np.abs(frequency_response(d, fine, method="direct").acceleration[s])
            assert r.figures.peak_transmissibility[s][p] == pytest.approx(t.max(), rel=2e-3)
            assert f_pk == pytest.approx(fine[np.argmax(t)], abs=0.01)


def test_peak_refinement_is_exact_for_a_gaussian_in_log_magnitude():
    f = np.linspace(0, 10, 101)
    centres = np.array([3.337, 5.0, 7.951])
    y = np.exp(-((f[None] - centres[:, None]) ** 2) / 0.8 + np.log([2.0, 3.0, 4.0])[:, None])
    value, where = peak(y, f)
    np.testing.assert_allclose(where, centres, atol=1e-12)
    np.testing.assert_allclose(value, [2.0, 3.0, 4.0], rtol=1e-12)


def test_a_pitching_clamp_couples_the_arms_in_the_natural_frequencies(cluster):
    from tests.core.models import asymmetric

    model = asymmetric(pitching=40.0)
    r = run_study(model, [parse_variation("large.mass_kg=uniform(0.7,0.9)")],
                  StudySettings(6, seed=2, chunk=3, frequency_hz=np.linspace(5, 80, 76)),
                  scheduler=cluster.scheduler_address)
    for p in range(6):
        d = with_parameters(model, {"large.mass_kg": float(r.values[p, 0])})
        np.testing.assert_allclose(r.figures.natural_frequency_hz[p], natural_frequencies(d)[:4],
                                   rtol=1e-12)


def test_a_study_is_reproducible_whatever_the_split(cluster):
    v = [parse_variation("large.mass_kg=normal(0.80,0.01)"), parse_variation(f"{EI}=uniform(1.7,2.1)")]
    a = run_study(FULL, v, StudySettings(60, seed=3, chunk=60), scheduler=cluster.scheduler_address)
    b = run_study(FULL, v, StudySettings(60, seed=3, chunk=7), scheduler=cluster.scheduler_address)
    c = run_study(FULL, v, StudySettings(60, seed=4, chunk=30), scheduler=cluster.scheduler_address)
    np.testing.assert_array_equal(a.values, b.values)
    for key, col in a.quantities().items():
        np.testing.assert_allclose(col, b.quantities()[key], rtol=1e-13, atol=0)
    assert not np.array_equal(a.values, c.values)


def test_the_draws_follow_their_distributions():
    rng = np.random.default_rng(0)
    n = 20000
    for dist, mean, sd in [
        (Distribution("normal", (0.8, 0.01)), 0.8, 0.01),
        (Distribution("uniform", (1.7, 2.1)), 1.9, 0.4 / np.sqrt(12)),
        (Distribution("triangular", (1.0, 1.5, 3.0)), 5.5 / 3,
         np.sqrt((1 + 2.25 + 9 - 1.5 - 3 - 4.5) / 18)),
        (Distribution("lognormal", (2.0, 0.1)), 2.0 * np.exp(0.005),
         2.0 * np.exp(0.005) * np.sqrt(np.exp(0.01) - 1)),
    ]:
        x = dist.sample(rng, n)
        assert dist.mean == pytest.approx(mean, rel=1e-12)
        assert abs(x.mean() - mean) < 5 * sd / np.sqrt(n)
        assert x.std() == pytest.approx(sd, rel=0.03)
    t = Distribution("truncnormal", (0.8, 0.05, 0.75, 0.82))
    x = t.sample(rng, n)
    assert x.min() >= 0.75 and x.max() <= 0.82
    assert abs(x.mean() - t.mean) < 5 * x.std() / np.sqrt(n)


@pytest.mark.parametrize("text, fragment", [
    ("large.mass_kg", "expected NAME=DIST"),
    ("large.mass_kg=gauss(1,2)", "unknown distribution"),
    ("large.mass_kg=normal(1)", "takes 2 numbers"),
    ("large.mass_kg=normal(1,-2)", "sd must be positive"),
    ("large.mass_kg=uniform(2,1)", "lo must be below hi"),
    ("large.mass_kg=normal(a,b)", "must be numbers"),
])
def test_bad_variations_are_refused(text, fragment):
    with pytest.raises(InputError, match=fragment):
        parse_variation(text)


def test_unknown_names_and_unphysical_draws_are_refused(tmp_path, capsys):
    model = str(SAMPLE / "sample_half_model.json")
    for vary, fragment in [("large.mas_kg=normal(0.8,0.01)", "no parameter 'large.mas_kg'"),
                           ("large.mass_kg=normal(0.8,0.5)", "outside the parameter's physical"),
                           ("large.mass_kg=normal(0.8", "expected NAME=DIST")]:
        code = main(["study", model, "--vary", vary, "--samples", "500", "--seed", "1",
                     "--out", str(tmp_path / "s")])
        assert code == 2
        err = capsys.readouterr().err
        assert fragment in err and "Traceback" not in err
    assert main(["study", model, "--vary", "large.mass_kg=normal(0.8,0.01)", "--samples",
                 "0", "--out", str(tmp_path / "s")]) == 2


def test_command_writes_tables_json_and_pictures_on_a_local_cluster(tmp_path, capsys,
                                                                    cluster):
    out = tmp_path / "study"
    code = main(["study", str(SAMPLE / "sample_damper.json"),
                 "--vary", "large.mass_kg=normal(0.80,0.01)",
                 "--vary", f"{EI}=uniform(1.7,2.1)", "--samples", "200", "--seed", "2",
                 "--points", "151", "--velocity", "0.1", "--velocity", "0.2",
                 "--workers", "1", "--chunk", "80", "--out", str(out), "--quiet"])
    assert code == 0
    assert "f1_hz" in capsys.readouterr().out
    samples = pd.read_csv(out / "samples.csv")
    assert len(samples) == 200
    assert {"large.mass_kg", EI, "f1_hz", "acc2_peak_transmissibility",
            "power_peak_W_at_0.2_m_s"} <= set(samples.columns)
    study = json.loads((out / "STUDY.json").read_text())
    assert study["format"] == "sbcore-study/1" and study["seed"] == 2
    s = study["statistics"]["f1_hz"]
    assert s["q05"] <= s["q50"] <= s["q95"]
    assert s["mean"] == pytest.approx(samples["f1_hz"].mean(), rel=1e-12)
    # power at twice the velocity is four times the power
    np.testing.assert_allclose(samples["power_peak_W_at_0.2_m_s"],
                               4 * samples["power_peak_W_at_0.1_m_s"], rtol=1e-12)
    bands = pd.read_csv(out / "bands.csv")
    assert len(bands) == 151
    assert np.all(bands["acc2_transmissibility_q05"] <= bands["acc2_transmissibility_q95"])
    for png in ("histograms.png", "bands.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the same seed again: the same samples file
    again = tmp_path / "again"
    assert main(["study", str(SAMPLE / "sample_damper.json"),
                 "--vary", "large.mass_kg=normal(0.80,0.01)",
                 "--vary", f"{EI}=uniform(1.7,2.1)", "--samples", "200", "--seed", "2",
                 "--points", "151", "--velocity", "0.1", "--velocity", "0.2",
                 "--scheduler", cluster.scheduler_address, "--chunk", "33", "--out",
                 str(again), "--quiet", "--no-plots"]) == 0
    pd.testing.assert_frame_equal(pd.read_csv(again / "samples.csv"), samples)


def test_study_and_batch_never_import_qt():
    code = ("import sys, sbcore.batch, sbcore.batch.study, sbcore.batch.study_report, "
            "sbcore.commands.batch, sbcore.commands.study\n"
            "from sbcore.batch.study_report import _png\n"
            "from matplotlib.figure import Figure\n"
            "import io, tempfile, pathlib\n"
            "_png(Figure(), pathlib.Path(tempfile.mkdtemp()) / 'x.png')\n"
            "bad = [m for m in sys.modules if m.startswith(('PySide', 'PyQt', 'shiboken'))]\n"
            "assert not bad, bad\n")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_write_study_is_atomic_and_complete(cluster, tmp_path):
    r = run_study(HALF, [parse_variation(f"{EI}=normal(1.8,0.05)")],
                  StudySettings(30, seed=1, chunk=30), scheduler=cluster.scheduler_address)
    paths = write_study(r, tmp_path / "s")
    assert sorted(p.name for p in (tmp_path / "s").iterdir()) == sorted(p.name for p in paths)
