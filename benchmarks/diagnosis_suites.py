"""The diagnosis' synthetic suites (``tests/diagnosis/*.py``) for the benchmark scripts.

The test tree is not an installed package: :func:`suite` loads ``tests/diagnosis`` as a
package from its folder (so that a suite's relative imports resolve) and imports one of
its modules.  One loader for ``bench_diagnosis.py``, ``qa_diagnosis.py`` and
``ladder_diagnosis.py`` (each kept its own copy before).
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from pathlib import Path
from types import ModuleType

FOLDER = Path(__file__).resolve().parents[1] / "tests" / "diagnosis"
PACKAGE = "diagnosis_suites_under_test"


def suite(name: str) -> ModuleType:
    """``tests/diagnosis/<name>.py`` (``"suite"``, ``"qa_suite"``, ``"ladder_suite"``,
    ``"ladder_holdout"`` ... ``"ladder_holdout9"``)."""
    if PACKAGE not in sys.modules:
        spec = importlib.util.spec_from_file_location(
            PACKAGE, FOLDER / "__init__.py", submodule_search_locations=[str(FOLDER)])
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[PACKAGE] = module
        spec.loader.exec_module(module)
    return importlib.import_module(f"{PACKAGE}.{name}")
