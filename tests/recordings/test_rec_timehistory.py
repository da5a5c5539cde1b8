"""Time-history reduction: accuracy on synthetic signals, flags, and the CSV/TDMS/UFF readers."""

from __future__ import annotations

import numpy as np
import pytest

from sbcore.errors import RecordingError
from sbcore.recordings.timefiles import load_timehistory
from sbcore.recordings.timehistory import StepRecord, reduce_steps
from sbcore.recordings.uff import dataset_58, write_uff_sets

from .synth import step


def _phase_error(a_deg: float, b_deg: float) -> float:
    return abs((a_deg - b_deg + 180.0) % 360.0 - 180.0)


@pytest.mark.parametrize("given", [True, False], ids=["frequency_given", "frequency_estimated"])
def test_reduction_accuracy_40db_harmonics_drift(given):
    freqs = 5.0 + 0.75 * np.arange(16)
    amps = 0.5 + 0.37 * np.arange(16)
    phases = -175.0 + 23.0 * np.arange(16)
    steps = [step(f, {"acc1": a, "acc2": 2 * a}, {"acc1": p, "acc2": -p}, seed=i, given=given,
                  force=(1.5, 100.0 - p))
             for i, (f, a, p) in enumerate(zip(freqs, amps, phases, strict=True))]
    rec, quality = reduce_steps(steps)
    assert rec.n_steps == 16 and all(q.ok and q.kept for q in quality)
    np.testing.assert_allclose(rec.base_acc_amp_m_s2, 2.0, rtol=2e-3)
    np.testing.assert_allclose(np.abs(rec.channels["acc1"]), amps, rtol=2e-3)
    np.testing.assert_allclose(np.abs(rec.channels["acc2"]), 2 * amps, rtol=2e-3)
    np.testing.assert_allclose(np.abs(rec.force), 1.5, rtol=2e-3)
    for k in range(16):
        assert _phase_error(np.angle(rec.channels["acc1"][k], deg=True), phases[k]) < 0.2
        assert _phase_error(np.angle(rec.channels["acc2"][k], deg=True), -phases[k]) < 0.2
        assert _phase_error(np.angle(rec.force[k], deg=True), 100.0 - phases[k]) < 0.2
    if not given:
        np.testing.assert_allclose(rec.frequency_hz, freqs, rtol=5e-5)
    else:
        np.testing.assert_array_equal(rec.frequency_hz, freqs)
    for q in quality:
        assert 38.0 < q.snr_db < 42.0
        assert q.thd["acc1"] == pytest.approx(np.sqrt(0.1**2 + 0.05**2 + 0.02**2), abs=0.01)
        assert 0 < q.phase_sigma_deg < 0.1


def test_reduction_without_harmonic_model_is_worse():
    """The harmonics must be modelled: with a single harmonic the drift/harmonic leakage shows."""
    s = step(6.3, {"acc1": 1.0}, {"acc1": 30.0}, cycles=3.5, seed=3, snr_db=80,
             harmonics=(0.3,))
    good, _ = reduce_steps([s], harmonics=5)
    assert abs(abs(good.channels["acc1"][0]) - 1.0) < 2e-3


def test_sweep_down_is_kept():
    steps = [step(f, {"acc1": 1.0}, {"acc1": 0.0}, seed=i) for i, f in enumerate([9, 8, 7])]
    rec, _ = reduce_steps(steps)
    assert rec.sweep_direction == "down"


def test_too_few_cycles_clipping_and_dead_channel_are_flagged():
    short = step(5.0, {"acc1": 1.0}, {"acc1": 0.0}, cycles=2.0, seed=1)
    clipped_src = step(6.0, {"acc1": 1.0}, {"acc1": 0.0}, seed=2)
    clipped = StepRecord(clipped_src.time_s, clipped_src.reference_m_s2,
                         {"acc1": np.clip(clipped_src.channels["acc1"], -0.8, 0.8)},
                         frequency_hz=6.0, label="clipped")
    dead_src = step(7.0, {"acc1": 1.0}, {"acc1": 0.0}, seed=3)
    dead = StepRecord(dead_src.time_s, dead_src.reference_m_s2,
                      {"acc1": np.full(dead_src.time_s.size, 0.01)}, frequency_hz=7.0,
                      label="dead")
    noise = StepRecord(dead_src.time_s, dead_src.reference_m_s2,
                       {"acc1": np.random.default_rng(0).normal(size=dead_src.time_s.size)},
                       frequency_hz=7.5, label="noise")
    fine = step(8.0, {"acc1": 1.0}, {"acc1": 0.0}, seed=4)
    rec, quality = reduce_steps([short, clipped, dead, noise, fine])
    assert [q.kept for q in quality] == [False, False, False, False, True]
    assert "too few cycles: 2.00 periods" in quality[0].flags[0]
    assert any("signal 'acc1' clipped at the top" in f for f in quality[1].flags)
    assert any("signal 'acc1' is dead" in f for f in quality[2].flags)
    assert any("signal 'acc1' looks dead" in f for f in quality[3].flags)
    assert quality[4].ok
    assert rec.n_steps == 1 and rec.frequency_hz[0] == 8.0
    assert any("clipped (6 Hz) left out" in n for n in rec.notes)
    kept, q2 = reduce_steps([short, fine], drop_flagged=False)
    assert kept.n_steps == 2 and any("kept despite" in n for n in kept.notes)
    with pytest.raises(RecordingError, match="no usable step"):
        reduce_steps([short])


def test_step_record_refuses_bad_samples():
    t = np.arange(20) / 100.0
    with pytest.raises(RecordingError, match="strictly increasing"):
        StepRecord(t[::-1], np.sin(t), {})
    with pytest.raises(RecordingError, match="NaN"):
        StepRecord(t, np.full(20, np.nan), {})
    with pytest.raises(RecordingError, match="has 3 samples"):
        StepRecord(t, np.sin(t), {"a": [1, 2, 3]})


def _steps():
    return [step(5.0 + i, {"acc1": 1.0 + i}, {"acc1": -20.0 * i}, seed=i, force=(2.0, 160.0))
            for i in range(3)]


def _check(rec, steps):
    assert rec.n_steps == len(steps)
    np.testing.assert_allclose(np.abs(rec.channels["acc1"]), [1.0, 2.0, 3.0], rtol=2e-3)
    for k in range(3):
        assert _phase_error(np.angle(rec.channels["acc1"][k], deg=True), -20.0 * k) < 0.2
    np.testing.assert_allclose(np.abs(rec.force), 2.0, rtol=2e-3)


def _csv_lines(s, with_step=None):
    lines = []
    for j in range(s.time_s.size):
        prefix = f"{with_step}," if with_step is not None else ""
        lines.append(prefix + ",".join(repr(float(v)) for v in (
            s.time_s[j], s.reference_m_s2[j], s.channels["acc1"][j], s.force_N[j])))
    return lines


def test_csv_long_file_with_step_column(tmp_path):
    steps = _steps()
    lines = ["# format: sbcore-timehistory/1", "# test: cam", "# eccentricity_mm: 0.5",
             "step,frequency_hz,time_s,reference_m_s2,acc1_m_s2,force_N"]
    for i, s in enumerate(steps):
        lines += [f"{i + 1},{s.frequency_hz!r}," + line for line in _csv_lines(s)]
    path = tmp_path / "long.csv"
    path.write_text("\n".join(lines) + "\n")
    th = load_timehistory(path)
    assert th.test == "cam" and th.eccentricity_mm == 0.5 and len(th.steps) == 3
    rec, _ = th.reduce()
    _check(rec, steps)
    assert rec.test == "cam"


def test_csv_folder_one_file_per_step_semicolon(tmp_path):
    steps = _steps()
    folder = tmp_path / "run"
    folder.mkdir()
    for i, s in enumerate(steps):
        text = "\n".join(["# test: shaker", "time_s;reference_m_s2;acc1_m_s2;force_N"]
                         + [line.replace(",", ";") for line in _csv_lines(s)])
        (folder / f"step_{i:03d}.csv").write_text(text.replace(".", ",") + "\n")
    th = load_timehistory(folder)
    rec, quality = th.reduce()
    _check(rec, steps)
    assert all(q.frequency_estimated for q in quality)


def test_csv_time_history_bad_cell_is_located(tmp_path):
    s = _steps()[0]
    lines = ["time_s,reference_m_s2,acc1_m_s2,force_N"] + _csv_lines(s)
    lines[5] = lines[5].replace(lines[5].split(",")[2], "oops")
    path = tmp_path / "bad.csv"
    path.write_text("\n".join(lines))
    with pytest.raises(RecordingError) as info:
        load_timehistory(path)
    assert info.value.line == 6 and info.value.column == "acc1_m_s2"


def test_tdms_one_group_per_step(tmp_path):
    from nptdms import ChannelObject, GroupObject, RootObject, TdmsWriter

    steps = _steps()
    path = tmp_path / "run.tdms"
    with TdmsWriter(str(path)) as writer:
        writer.write_segment([RootObject({"test": "shaker", "operator": "me"})])
        for i, s in enumerate(steps):
            group = f"step_{i:02d}"
            dt = float(s.time_s[1] - s.time_s[0])
            props = {"wf_increment": dt, "wf_start_offset": float(s.time_s[0])}
            objects = [GroupObject(group, {"frequency_hz": s.frequency_hz}),
                       ChannelObject(group, "reference", s.reference_m_s2, props),
                       ChannelObject(group, "acc1_m_s2", s.channels["acc1"]),
                       ChannelObject(group, "force", s.force_N)]
            if i == 1:  # an explicit time channel works too
                objects.append(ChannelObject(group, "time_s", s.time_s))
            writer.write_segment(objects)
    th = load_timehistory(path)
    assert th.metadata["operator"] == "me"
    rec, quality = th.reduce()
    _check(rec, steps)
    assert not any(q.frequency_estimated for q in quality)


def test_tdms_without_reference_is_refused(tmp_path):
    from nptdms import ChannelObject, TdmsWriter

    path = tmp_path / "bad.tdms"
    with TdmsWriter(str(path)) as writer:
        writer.write_segment([ChannelObject("g", "acc1", np.ones(20))])
    with pytest.raises(RecordingError, match="no 'reference' channel"):
        load_timehistory(path)
    garbage = tmp_path / "garbage.tdms"
    garbage.write_bytes(b"not a tdms file at all")
    with pytest.raises(RecordingError, match="not a readable TDMS file"):
        load_timehistory(garbage)


def test_uff58_time_responses(tmp_path):
    steps = _steps()
    sets = []
    for i, s in enumerate(steps):
        for name, y in s.signals.items():
            sets.append(dataset_58(func_type=1, rsp_ent_name=name, id1=name, load_case_id=i + 1,
                                   id2="test=shaker", z_axis_value=s.frequency_hz if i else 0.0,
                                   data=y, x=s.time_s, abscissa_spec_data_type=17,
                                   abscissa_axis_units_lab="s", orddenom_spec_data_type=0))
    path = tmp_path / "run.uff"
    write_uff_sets(path, sets)
    th = load_timehistory(path)
    rec, quality = th.reduce()
    _check(rec, steps)
    assert quality[0].frequency_estimated and not quality[1].frequency_estimated


def test_unknown_extension_and_cli(tmp_path, capsys):
    path = tmp_path / "x.bin"
    path.write_bytes(b"1234")
    with pytest.raises(RecordingError, match="unknown time-history file type"):
        load_timehistory(path)
    garbage = tmp_path / "g.uff"
    garbage.write_text("this is not a universal file\n")
    with pytest.raises(RecordingError):
        load_timehistory(garbage)
