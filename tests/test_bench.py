"""``relume bench``'s registry of sections and how the command line reaches it (the figures are measured, not
tested: see docs/benchmarks.md)."""

import os
import subprocess
import sys

from conftest import DATA, ROOT, assert_refused, relume
from relume.bench import NAMES, SECTIONS
from relume.bench.common import default_data


def test_the_registry_names_each_section_once_with_a_function_and_one_line():
    assert len(set(NAMES)) == len(NAMES) == len(SECTIONS)
    for section in SECTIONS:
        assert callable(section.function)
        assert section.about and "\n" not in section.about and len(section.about) < 100


def test_only_takes_the_registry_names_and_lists_them():
    help_text = relume("bench", "--help").stdout
    assert ", ".join(NAMES) in " ".join(help_text.split())
    assert_refused(relume("bench", "--only", "nope"), "invalid choice", *NAMES)


def test_other_commands_do_not_import_bench():
    code = "import sys, relume.cli as c; c._parser().parse_args(['serve', 'x']); print('relume.bench' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout.strip() == "False"
    package = os.path.join(ROOT, "builder", "relume")
    for name in os.listdir(package):
        if name.endswith(".py") and name not in ("cli.py", "commands.py"):
            with open(os.path.join(package, name), encoding="utf-8") as f:
                assert ".bench" not in f.read(), name


def test_default_data_is_the_shared_folder_beside_the_checkout():
    assert default_data() == DATA


def test_a_section_runs_and_prints_its_table(tmp_path):
    result = relume("bench", "--quick", "--only", "files", "--markdown", tmp_path / "bench.md")
    assert result.returncode == 0, result.stderr
    assert "### files" in result.stdout and "| hsh3 | .rti HSH, 9 terms |" in result.stdout
    assert "### mask" not in result.stdout
    assert "### files" in (tmp_path / "bench.md").read_text()


def test_the_local_reference_interpolates_the_captured_lights():
    import numpy as np

    from relume.bench.reference import NEAREST, local_rbf
    from relume.core.lights import light_directions

    lights = light_directions(30, "dome")
    near, weights = local_rbf(lights, lights[7], 1.0)
    assert len(near) == NEAREST and near[0] == 7
    np.testing.assert_allclose(weights, np.eye(NEAREST)[0], atol=1e-6)  # a captured light gives its own image
    _, between = local_rbf(lights, (lights[7] + lights[near[1]]) / 2, 1.0)
    assert between[:2].min() > 0.2  # halfway between two lights, both count
