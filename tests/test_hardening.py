"""Extreme, malformed and hostile inputs: exit status 2, one line naming the key, no
traceback, no file changed (issue: bounded inputs and resources)."""

from pathlib import Path

import pytest

from evolve.cli import main

CASES = Path(__file__).resolve().parents[1] / "cases"
QUICK = str(CASES / "quickstart.toml")


def refused(capsys, argv, *needles):
    """Run the CLI in-process; assert exit 2, one stderr line containing *needles*."""
    rc = main(argv)
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert rc == 2, (rc, err)
    assert len(lines) == 1 and lines[0].startswith("evolve: error: "), err
    assert "Traceback" not in err
    for n in needles:
        assert n in lines[0], (n, lines[0])
    return lines[0]


EXTREME = [
    ("hertz.coefficient=1e300", "hertz.coefficient"),
    ("operation.speed_kmh=1e300", "operation.speed_kmh"),
    ("supports.pad_stiffness=1e300", "supports.pad_stiffness"),
    ("timedomain.model_length=1e5", "timedomain.model_length"),
    ("timedomain.cutoff_frequency=1e9", "timedomain.cutoff_frequency"),
    (f"evolution.seed={2 ** 70}", "evolution.seed"),
    (f"evolution.passes={10 ** 20}", "evolution.passes"),
    ("timedomain.time_step=1e-9", "timedomain.time_step"),
    ("rail.density=1e300", "rail.density"),
    ("rail.youngs_modulus=1e300", "rail.youngs_modulus"),
    ("evolution.initial_band_levels_db=[1e300, 0, 0, 0, 0, 0, 0, 0]",
     "evolution.initial_band_levels_db"),
    ("evolution.initial_band_levels_db=[1e7, 0, 0, 0, 0, 0, 0, 0]",
     "evolution.initial_band_levels_db"),
    ("evolution.initial_band_levels_db=[-1e300, 0, 0, 0, 0, 0, 0, 0]",
     "evolution.initial_band_levels_db"),
    ("evolution.seed=-1", "evolution.seed"),
    ('case.name="../../escaped"', "case.name"),
]


@pytest.mark.parametrize("override,key", EXTREME, ids=[k for _, k in EXTREME])
def test_extreme_case_values_are_refused_naming_the_key(tmp_path, capsys, override, key):
    out = tmp_path / "x.h5"
    refused(capsys, ["run", QUICK, "-o", str(out), "--passes", "1", "--quiet", "--set", override],
            key)
    assert not out.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("override,key", [
    ("timedomain.time_step=1e-8", "timedomain.time_step"),           # 4.6e7 steps x 4 wheels
    ("timedomain.model_length=1000", "timedomain.model_length"),     # 1.3e4 degrees of freedom
    ("timedomain.cutoff_frequency=1e5", "timedomain.cutoff_frequency"),
])
def test_runs_that_would_not_fit_in_memory_are_refused_with_the_estimate(tmp_path, capsys,
                                                                         monkeypatch, override, key):
    from evolve import resources

    monkeypatch.setattr(resources, "available_memory", lambda: 8 << 30)  # an 8 GiB machine
    line = refused(capsys, ["run", QUICK, "-o", str(tmp_path / "x.h5"), "--passes", "1",
                            "--quiet", "--set", override], key, "memory", "available")
    assert "GiB" in line or "TiB" in line


def test_passes_beyond_the_range_are_refused(tmp_path, capsys):
    refused(capsys, ["run", QUICK, "-o", str(tmp_path / "x.h5"), "--quiet",
                     "--passes", "99999999999999999999"], "--passes")
    assert list(tmp_path.iterdir()) == []
