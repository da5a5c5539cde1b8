"""The characteristic test: closed-form checks, recovery of a known synthetic truth within the
stated uncertainty, the pass/fail logic, the command and its PDF report."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sbcore
from sbcore.characteristic import (
    MinimumPower,
    characteristic_curves,
    evaluate_characteristic,
    model_curves,
    parse_declared,
)
from sbcore.cli import main
from sbcore.errors import InputError
from sbcore.recordings import SteppedSine, load_steppedsine
from sbcore.recordings.derived import dissipated_power_W
from sbcore.testing import Noise, ShakerTest, Truth, simulate

SAMPLE = Path(__file__).resolve().parents[2] / "sample_data"


def sdof_recording(f: np.ndarray, v: float = 0.1) -> tuple[SteppedSine, float, float]:
    """A clamp of 0.3 kg carrying a 1.2 kg mass on a spring (fn = 12 Hz, zeta = 0.04),
    driven at constant velocity; returns the recording and the true |Z| and Re(Z) peaks."""
    mc, m, fn, zeta = 0.3, 1.2, 12.0, 0.04
    k = m * (2 * np.pi * fn) ** 2
    c = 2 * zeta * np.sqrt(k * m)

    def apparent_mass(freq):
        s = 2j * np.pi * freq
        return mc + m * (k + c * s) / (m * s * s + c * s + k)

    omega = 2 * np.pi * f
    a0 = omega * v
    rec = SteppedSine(frequency_hz=f, base_acc_amp_m_s2=a0, channels={},
                      force=apparent_mass(f) * a0, test="shaker")
    fine = np.linspace(8, 16, 2_000_001)       # brute force, independent of the estimator
    z = 2j * np.pi * fine * apparent_mass(fine)
    return rec, float(fine[np.argmax(np.abs(z))]), float(fine[np.argmax(z.real)])


def test_closed_form_sdof_peaks_are_exact_without_noise():
    f = np.arange(5.0, 30.0, 0.5)
    rec, z_true, p_true = sdof_recording(f)
    result = evaluate_characteristic(rec)
    (zp,) = result.impedance_peaks
    (pp,) = result.power_peaks
    assert zp.method == pp.method == "sdof-fit"
    assert abs(zp.frequency_hz - z_true) < 1e-5
    assert abs(pp.frequency_hz - p_true) < 1e-5
    # the power peak is the damped natural frequency region, |Z| peaks below it
    assert zp.frequency_hz < pp.frequency_hz
    np.testing.assert_allclose(result.curves.velocity_amp_m_s, 0.1, rtol=1e-12)
    assert result.curves.nominal_velocity_m_s == 0.1


def test_power_identities():
    rec = load_steppedsine(SAMPLE / "shaker_0p1ms.csv")
    curves, _ = characteristic_curves(rec, 0.1)
    order = np.argsort(rec.frequency_hz)
    np.testing.assert_allclose(curves.power_W, dissipated_power_W(
        rec.frequency_hz, rec.base_acc_amp_m_s2, rec.force)[order], rtol=1e-12)
    np.testing.assert_allclose(curves.power_at_nominal_W,
                               curves.power_W * (0.1 / curves.velocity_amp_m_s) ** 2, rtol=1e-10)
    np.testing.assert_allclose(curves.impedance_magnitude_N_s_m,
                               curves.force_amp_N / curves.velocity_amp_m_s, rtol=1e-12)


@pytest.fixture(scope="module")
def damper():
    return sbcore.load_damper(SAMPLE / "sample_damper.json")


def test_synthetic_truth_recovered_within_the_stated_uncertainty(damper):
    """Ten noisy shaker tests of a known linear damper (2 % / 1 deg readings): the true
    |Z| and power peaks (from the model on a fine grid) lie within U of the estimates in at
    least 90 % of the cases, and U is honest, not inflated (median |error| / U near the
    0.34 of a calibrated k = 2 uncertainty) and small (< 1 % of f)."""
    truth = model_curves(damper, np.geomspace(5, 80, 50), 0.1).peaks
    ratios = {"impedance": [], "power": []}
    for seed in range(10):
        rec = simulate(Truth(damper), ShakerTest(points=60), rng=seed,
                       noise=Noise(0.02, 1.0, 0.01, 0.5))
        result = evaluate_characteristic(rec)
        for curve, peaks in (("impedance", result.impedance_peaks),
                             ("power", result.power_peaks)):
            assert len(peaks) == 4
            for true, est in zip([p for p in truth if p.curve == curve], peaks, strict=True):
                assert est.uncertainty_hz < 0.01 * true.frequency_hz
                ratios[curve].append(abs(est.frequency_hz - true.frequency_hz)
                                     / est.uncertainty_hz)
    for curve, r in ratios.items():
        r = np.array(r)
        assert np.mean(r <= 1.0) >= 0.9, (curve, r)
        assert 0.1 < np.median(r) < 0.7, (curve, np.median(r))


def test_declared_power_and_velocity_checks(damper):
    rec = simulate(Truth(damper), ShakerTest(points=80), rng=3, noise=Noise(0.01, 0.5, 0, 0))
    truth = [p.frequency_hz for p in model_curves(damper, rec.frequency_hz, 0.1).peaks
             if p.curve == "impedance"]
    ok = evaluate_characteristic(rec, declared_hz=[1.03 * f for f in truth],
                                 tolerance_percent=5, nominal_velocity_m_s=0.1)
    assert [c.passed for c in ok.checks[:4]] == [True] * 4
    assert all(abs(c.deviation_percent + 2.9) < 0.5 for c in ok.checks[:4])
    tight = evaluate_characteristic(rec, declared_hz=[1.03 * f for f in truth],
                                    tolerance_percent=2, nominal_velocity_m_s=0.1)
    assert not any(c.passed for c in tight.checks[:4]) and not tight.passed
    # the power away from resonances is the small real part of a nearly imaginary Z:
    # a test of the check, not of the noise, uses quiet phase readings
    rec = simulate(Truth(damper), ShakerTest(points=80), rng=3, noise=Noise(0.01, 0.02, 0, 0))
    model_power = model_curves(damper, rec.frequency_hz, 0.1).power_at_nominal_W
    order = np.argsort(rec.frequency_hz)
    f = rec.frequency_hz[order]
    low = MinimumPower(f, 0.7 * model_power[order])
    high = MinimumPower(f, 1.3 * model_power[order])
    assert evaluate_characteristic(rec, minimum_power=low, nominal_velocity_m_s=0.1
                                   ).checks[0].passed
    failing = evaluate_characteristic(rec, minimum_power=high, nominal_velocity_m_s=0.1)
    assert not failing.checks[0].passed and "below" in failing.checks[0].measured
    # the simulated controller holds 0.1 m/s within about 6 %
    v = evaluate_characteristic(rec, nominal_velocity_m_s=0.1, velocity_tolerance_percent=10)
    assert v.checks[-1].passed
    v = evaluate_characteristic(rec, nominal_velocity_m_s=0.1, velocity_tolerance_percent=2)
    assert not v.checks[-1].passed


def test_minimum_power_interpolates_log_log_and_only_inside():
    mp = MinimumPower(np.array([10.0, 40.0]), np.array([1.0, 16.0]))
    np.testing.assert_allclose(mp.at(np.array([20.0])), [4.0])
    assert np.isnan(mp.at(np.array([5.0, 50.0]))).all()


def test_parse_declared():
    assert parse_declared("15, 8.2,41") == (8.2, 15.0, 41.0)
    for bad in ("8,x", "8,-1", "8,8", ""):
        with pytest.raises(InputError):
            parse_declared(bad)


def test_command_writes_report_and_tables(tmp_path, capsys):
    minp = tmp_path / "min.csv"
    minp.write_text("frequency_hz,min_power_W\n6,0.001\n70,0.002\n")
    report, table, checks = tmp_path / "r.pdf", tmp_path / "t.csv", tmp_path / "c.csv"
    code = main(["characteristic", str(SAMPLE / "shaker_0p1ms.csv"), "--declared",
                 "7.3,13.2,36,67", "--tolerance", "3", "--min-power", str(minp), "--model",
                 str(SAMPLE / "sample_damper.json"), "--report", str(report), "--table",
                 str(table), "--checks", str(checks)])
    assert code == 0
    out = capsys.readouterr().out
    assert "verdict:" in out and "|Z| peaks [Hz]" in out
    data = report.read_bytes()
    assert data.startswith(b"%PDF") and len(data) > 20_000
    text = table.read_text()
    assert "# format: sbcore-characteristic/1" in text and "sha256" in text
    assert "model_impedance_abs_N_s_m" in text
    assert checks.read_text().count("\n") == 1 + 4 + 2


@pytest.mark.parametrize("args,words", [
    (["--declared", "8,abc"], "not a number"),
    (["--min-power", "MISSING.csv"], "no such file"),
])
def test_command_refuses_bad_input(args, words, tmp_path, capsys):
    code = main(["characteristic", str(SAMPLE / "shaker_0p1ms.csv"), *args, "--report",
                 str(tmp_path / "r.pdf"), "--table", str(tmp_path / "t.csv")])
    assert code == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err
    assert not (tmp_path / "r.pdf").exists()


def test_bad_minimum_power_names_line_and_column(tmp_path, capsys):
    minp = tmp_path / "min.csv"
    minp.write_text("frequency_hz,min_power_W\n6,0.001\n5,0.002\n")
    code = main(["characteristic", str(SAMPLE / "shaker_0p1ms.csv"), "--min-power", str(minp),
                 "--report", str(tmp_path / "r.pdf"), "--table", str(tmp_path / "t.csv")])
    assert code == 2
    assert "line 3, column 'frequency_hz'" in capsys.readouterr().err


def test_recording_without_force_is_refused(tmp_path, capsys):
    rec = tmp_path / "noforce.csv"
    rec.write_text("# test: shaker\nfrequency_hz,base_acc_amp_m_s2,acc1_amp_m_s2,acc1_phase_deg\n"
                   + "".join(f"{f},{f},{f},0\n" for f in range(5, 12)))
    code = main(["characteristic", str(rec), "--report", str(tmp_path / "r.pdf"), "--table",
                 str(tmp_path / "t.csv")])
    assert code == 2
    assert "needs the clamp force" in capsys.readouterr().err


def test_report_loads_no_gui_toolkit(tmp_path):
    script = (
        "import sys\n"
        "from sbcore.characteristic import evaluate_characteristic\n"
        "from sbcore.characteristic_report import write_report_pdf\n"
        "from sbcore.recordings import load_steppedsine\n"
        f"r = evaluate_characteristic(load_steppedsine({str(SAMPLE / 'shaker_0p1ms.csv')!r}))\n"
        f"write_report_pdf(r, {str(tmp_path / 'x.pdf')!r})\n"
        "bad = [m for m in sys.modules if m.startswith(('PySide6', 'PyQt', 'tkinter'))]\n"
        "assert not bad, bad\n")
    subprocess.run([sys.executable, "-c", script], check=True, timeout=120)
