"""Make the before/after figures of docs/diagnosis.md (needs matplotlib, not a dependency).

Usage: ``python docs/img/diagnosis_plots.py`` from the repository root.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sbcore.diagnosis import diagnose  # noqa: E402
from sbcore.diagnosis.report import curve_rows  # noqa: E402

HERE = Path(__file__).resolve().parent
SUITE = HERE.parents[1] / "tests" / "diagnosis" / "suite.py"

# campaign -> channels to draw
FIGURES = {
    "missing_arm_paper": ("force", "acc2"),
    "friction_half_cam": ("acc2",),
    "sensor_mass_compact_shaker": ("tip", "force"),
    "clamp_full_cam": ("acc1", "force"),
    "null_full_cam": ("acc2",),
}


def _suite():
    spec = importlib.util.spec_from_file_location("diagnosis_suite", SUITE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def main() -> None:
    cases = {c.name: c for c in _suite().CASES}
    for name, channels in FIGURES.items():
        case = cases[name]
        d = diagnose(case.model, case.recordings(), seed=1)
        rows = curve_rows(d)
        fig, axes = plt.subplots(1, len(channels), figsize=(max(5.2 * len(channels), 7.5), 3.8),
                                 squeeze=False)
        names = {}
        for lab, rec in zip(d.campaign.labels, d.campaign.recordings, strict=True):
            names[lab] = f"{rec.eccentricity_mm:g} mm" if rec.eccentricity_mm else rec.test
        datasets = sorted({r[0] for r in rows})
        colours = plt.cm.viridis(np.linspace(0, 0.85, len(datasets)))
        for ax, ch in zip(axes[0], channels, strict=True):
            for ds, col in zip(datasets, colours, strict=True):
                sel = [r for r in rows if r[0] == ds and r[1] == ch]
                sel.sort(key=lambda r: r[2])
                f = np.array([r[2] for r in sel])
                ax.plot(f, [r[3] for r in sel], "o", ms=2.5, color=col, label=f"data {names[ds]}")
                ax.plot(f, [r[5] for r in sel], "--", lw=1, color=col)
                ax.plot(f, [r[7] for r in sel], "-", lw=1.2, color=col)
            unit = "N" if ch == "force" else "m/s²"
            ax.set_xlabel("frequency [Hz]")
            ax.set_ylabel(f"{ch} amplitude [{unit}]")
            ax.set_yscale("log")
            if case.tests and type(case.tests[0]).__name__ == "ShakerTest":
                ax.set_xscale("log")
            ax.grid(alpha=0.3)
        axes[0][0].legend(fontsize=6, loc="best")
        be = d.best.error if d.best else d.baseline_error
        fig.suptitle(f"{name}: verdict {d.verdict}\nerror {100 * d.baseline_error:.1f} % "
                     f"(dashed, baseline) → {100 * be:.1f} % (solid, best)", fontsize=9)
        fig.tight_layout()
        out = HERE / f"diagnosis_{name}.png"
        fig.savefig(out, dpi=110)
        plt.close(fig)
        print(out)


if __name__ == "__main__":
    main()
