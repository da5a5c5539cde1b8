"""``sbcore info``: stepped-sine summaries, several amplitude levels, time histories, UFF."""

from __future__ import annotations

import numpy as np

from sbcore.cli import main
from sbcore.recordings import SteppedSine, save_steppedsine
from sbcore.recordings.uff import save_steppedsine_uff

from .synth import step


def _cam(f, ecc_mm, fn, zeta):
    base = ecc_mm * 1e-3 * (2 * np.pi * f) ** 2
    r = f / fn
    t = (1 + 2j * zeta * r) / (1 - r**2 + 2j * zeta * r)
    return SteppedSine(f, base, {"acc1": t * base}, force=0.9 * t * base, test="cam",
                       eccentricity_mm=ecc_mm)


def test_info_summary_and_amplitude_table(tmp_path, capsys):
    f = np.arange(5.0, 17.0, 0.25)
    paths = []
    for ecc, fn in ((0.25, 10.0), (1.5, 9.4)):  # the resonance falls with amplitude
        path = tmp_path / f"cam_{ecc}mm.csv"
        save_steppedsine(_cam(f, ecc, fn, 0.03), path)
        paths.append(str(path))
    assert main(["info", *paths]) == 0
    out = capsys.readouterr().out
    assert "test: cam, eccentricity 0.25 mm" in out
    assert "sweep: up, 48 steps, 5 -> 16.75 Hz, step 0.25 Hz" in out
    assert "sensor / base acceleration" in out and "P_aa" in out
    assert "resonance vs amplitude" in out
    rows = [line for line in out.splitlines() if line.strip().startswith("acc1 ") and "cam_" in line]
    assert len(rows) == 2
    assert "10.0000" in rows[0] and "9.4000" in rows[1]


def test_info_sweep_down_and_notes(tmp_path, capsys):
    path = tmp_path / "down.csv"
    path.write_text("frequency_hz;base_acc_amp_m_s2;acc1_amp_m_s2;acc1_phase_deg\n"
                    "7,5;1,2;1,3;-2\n7;1,1;1,2;-1\n")
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    assert "sweep: down, 2 steps, 7.5 -> 7 Hz" in out
    assert "assumed:" in out and "decimal point" in out and "assumed 'shaker'" in out


def test_info_reduces_time_histories(tmp_path, capsys):
    from nptdms import ChannelObject, GroupObject, RootObject, TdmsWriter

    steps = [step(6.0 + i, {"acc1": 1.0}, {"acc1": -5.0}, seed=i) for i in range(3)]
    steps.append(step(9.0, {"acc1": 1.0}, {"acc1": -5.0}, cycles=1.5, seed=9))
    path = tmp_path / "run.tdms"
    with TdmsWriter(str(path)) as writer:
        writer.write_segment([RootObject({"test": "shaker"})])
        for i, s in enumerate(steps):
            props = {"wf_increment": float(s.time_s[1] - s.time_s[0])}
            writer.write_segment([GroupObject(f"s{i}", {"frequency_hz": s.frequency_hz}),
                                  ChannelObject(f"s{i}", "reference", s.reference_m_s2, props),
                                  ChannelObject(f"s{i}", "acc1", s.channels["acc1"])])
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    assert "sweep: up, 3 steps" in out
    assert "LEFT OUT: too few cycles" in out
    assert "time-history steps" in out


def test_info_on_time_history_csv_and_uff(tmp_path, capsys):
    s = step(7.0, {"acc1": 1.0}, {"acc1": 10.0}, seed=1)
    lines = ["time_s,reference_m_s2,acc1_m_s2"] + [
        f"{float(s.time_s[j])!r},{float(s.reference_m_s2[j])!r},"
        f"{float(s.channels['acc1'][j])!r}"
        for j in range(s.time_s.size)]
    path = tmp_path / "th.csv"
    path.write_text("\n".join(lines) + "\n")
    assert main(["info", str(path)]) == 0
    assert "channels: acc1" in capsys.readouterr().out
    uff = tmp_path / "rec.uff"
    save_steppedsine_uff(_cam(np.arange(5.0, 17.0, 0.25), 0.5, 10.0, 0.03), uff)
    assert main(["info", str(uff)]) == 0
    assert "test: cam, eccentricity 0.5 mm" in capsys.readouterr().out
    bad = tmp_path / "bad.uff"
    bad.write_text("garbage\n")
    assert main(["info", str(bad)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "Traceback" not in err
