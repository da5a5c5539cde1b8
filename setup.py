"""Build hook: the top-level ``resources/`` folder is shipped as ``sbcore/_resources``.

The configuration lives in ``pyproject.toml``; this only copies the bundled resources
(icons, style sheet, conductor library, report templates) into the built package, where
:func:`sbcore.resources.resource_dir` finds them in an installed wheel.
"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py


class BuildPyWithResources(build_py):
    def run(self) -> None:
        super().run()
        source = Path(__file__).resolve().parent / "resources"
        target = Path(self.build_lib) / "sbcore" / "_resources"
        if source.is_dir():
            shutil.copytree(source, target, dirs_exist_ok=True)


setup(cmdclass={"build_py": BuildPyWithResources})
