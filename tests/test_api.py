"""The README's Python example runs, and the API returns the data the files hold."""

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

import evolve
from evolve.errors import InputError

ROOT = Path(__file__).resolve().parents[1]


def readme_example() -> str:
    text = (ROOT / "README.md").read_text()
    section = text.split("## Python API", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert len(blocks) == 1
    return blocks[0]


def test_readme_python_example_runs(tmp_path, monkeypatch, capsys):
    pytest.importorskip("xarray")
    shutil.copytree(ROOT / "cases", tmp_path / "cases")
    monkeypatch.chdir(tmp_path)
    ns = {}
    exec(compile(readme_example(), "README.md", "exec"), ns)
    run = ns["run"]
    assert isinstance(run, evolve.Run) and run.passages_done == 10
    assert (tmp_path / "medium-compare.png").stat().st_size > 1000
    # the data objects hold what the file holds
    reread = evolve.open_run("medium.h5")
    assert np.array_equal(reread.profile, run.profile)
    assert np.array_equal(ns["snapshots"].profile.values[-1], run.profile)
    assert ns["summary"].sizes == {"passage": 10, "wheel": 4}
    assert np.array_equal(reread.growth, ns["cmp"].run_growth, equal_nan=True)
    # resume is bit-identical to one run of 10 passages
    one = evolve.run(ns["case"].with_overrides(["evolution.passes=10"]), "one.h5")
    assert np.array_equal(one.profile, run.profile)
    with pytest.raises(InputError, match="exists"):
        evolve.run(ns["case"], "one.h5")


def test_api_names_are_not_shadowed_by_submodules():
    import evolve.compare  # noqa: F401  (submodules become package attributes on import)
    import evolve.linear  # noqa: F401

    for name in evolve.__all__:
        assert not isinstance(getattr(evolve, name), type(evolve)), name
