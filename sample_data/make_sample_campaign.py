"""Generate the bundled sample campaign from a concealed "truth".

    python sample_data/make_sample_campaign.py [--out sample_data] [--seed 2026]

The engineer's belief is ``sample_half_model.json``: the large half of the damper, linear,
massless accelerometers.  The recordings come from a richer truth, written to
``concealed/truth.json`` (a file the application does not read):

* the full asymmetric damper (the small arm is present: it shows in the shaker test's
  clamp force, and nowhere in the large arm's accelerations, as the clamp is rigid);
* amplitude-dependent strand friction in both cables (an Iwan/Masing moment--curvature
  law, simulated by harmonic balance with 3 harmonics): the resonance falls and the
  damping changes as the cam eccentricity grows;
* a 15 g accelerometer at the cable end (``acc2``) that the model takes as massless;
* cable stiffness and loss factor different from the model's starting values;
* measurement errors: 2 % magnitude and 1 degree phase noise per reading, 1 % / 0.5 degree
  calibration error per channel.

Recordings: cam tests at 0.25, 0.5, 0.75, 1.25 and 1.5 mm, 5--17 Hz in 0.25 Hz steps,
accelerometers at the cable middle (acc1) and end (acc2); a shaker characteristic test
5--80 Hz (150 log-spaced steps) at about 0.1 m/s clamp velocity with force; and the
0.5 mm cam test once more as raw time histories (``raw/``), for the reduction.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from sbcore.hbm.damper import StrandFriction
from sbcore.modelfile import damper_to_dict, load_damper, write_json_atomic
from sbcore.parameters import with_parameters
from sbcore.recordings import save_steppedsine
from sbcore.recordings.timewriter import write_timehistory_csv
from sbcore.testing import CamTest, Noise, ShakerTest, Truth, simulate, time_histories

HERE = Path(__file__).resolve().parent
ECCENTRICITIES_MM = (0.25, 0.5, 0.75, 1.25, 1.5)
NOISE = Noise(magnitude_rel=0.02, phase_deg=1.0, calibration_rel=0.01, calibration_phase_deg=0.5)
FRICTION = dict(slip_fraction=0.5, slip_curvature_per_m=(0.1, 0.3, 0.8, 2.0))


def truth() -> Truth:
    full = load_damper(HERE / "sample_damper.json")
    full = with_parameters(full, {
        "large.bending_stiffness_Nm2": 2.05, "large.eta_i_rad_s": 3.5,
        "small.bending_stiffness_Nm2": 2.05, "small.eta_i_rad_s": 3.5,
        "acc2.mass_kg": 0.015,
    })
    full = replace(full, name="concealed truth of the sample campaign")
    friction = tuple(StrandFriction(a.name, **FRICTION) for a in full.arms)
    return Truth(full, friction, harmonics=3)


def tag(e_mm: float) -> str:
    return f"{e_mm:g}".replace(".", "p")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(HERE), help="output folder (default: sample_data)")
    parser.add_argument("--seed", type=int, default=2026)
    args = parser.parse_args()
    out = Path(args.out)
    (out / "raw").mkdir(parents=True, exist_ok=True)
    (out / "concealed").mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(args.seed)
    t = truth()
    meta = {"rig": "cam machine", "reference": "accelerometer on the connecting rod",
            "generated_by": "sample_data/make_sample_campaign.py"}
    for e in ECCENTRICITIES_MM:
        rec = simulate(t, CamTest(e), ["acc1", "acc2"], rng=rng, noise=NOISE, force=False,
                       metadata=meta)
        save_steppedsine(rec, out / f"cam_{tag(e)}mm.csv")
        if e == 0.5:
            steps = time_histories(rec, rng=rng)
            write_timehistory_csv(steps, str(out / "raw" / f"cam_{tag(e)}mm_timehistory.csv"),
                                  test="cam", eccentricity_mm=e)
        print(f"cam {e} mm written")
    shaker_meta = {"rig": "electromechanical shaker", "control": "clamp velocity 0.1 m/s",
                   "generated_by": "sample_data/make_sample_campaign.py"}
    rec = simulate(t, ShakerTest(), ["acc1", "acc2"], rng=rng, noise=NOISE, force=True,
                   metadata=shaker_meta)
    save_steppedsine(rec, out / "shaker_0p1ms.csv")
    print("shaker written")
    concealed = {
        "note": "What the sample recordings conceal. The application never reads this file.",
        "truth_model": damper_to_dict(t.damper),
        "strand_friction": [
            {"arm": f.arm, "slip_fraction": f.slip_fraction,
             "slip_curvature_per_m": list(f.thresholds)} for f in t.nonlinearities
        ],
        "harmonics": t.harmonics,
        "noise": {"magnitude_rel": NOISE.magnitude_rel, "phase_deg": NOISE.phase_deg,
                  "calibration_rel": NOISE.calibration_rel,
                  "calibration_phase_deg": NOISE.calibration_phase_deg},
        "seed": args.seed,
        "effects_hidden_from_the_half_model": [
            "missing_arm (small arm: mass 0.55 kg, cable 0.070 m)",
            "friction_hysteresis (both cables)",
            "sensor_mass (acc2: 0.015 kg)",
        ],
    }
    write_json_atomic(concealed, out / "concealed" / "truth.json")
    print(json.dumps(concealed["effects_hidden_from_the_half_model"]))


if __name__ == "__main__":
    main()
