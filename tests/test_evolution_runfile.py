"""Run file, checkpoints, resume and the run/resume/info/plot commands."""

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from evolve.cli import main
from evolve.evolution.runfile import open_run, run_lock, stale_temporaries

ROOT = Path(__file__).resolve().parents[1]


def write_case(tmp_path, name="small", **evolution):
    """The medium Class 87 case on a 0.2 m section with a random initial profile."""
    settings = dict(section_length=0.2, cell_size=0.25e-3, passes=6, snapshot_interval=2,
                    checkpoint_interval=2, wear_scale=20.0, seed=1, initial='"spectrum"',
                    initial_band_wavelengths="[0.1, 0.05, 0.025, 0.01, 0.005]",
                    initial_band_levels_db="[5.0, 0.0, -5.0, -10.0, -15.0]")
    settings.update(evolution)
    text = (ROOT / "cases" / "class87-medium.toml").read_text()
    text = text.replace('name = "class87-medium"', f'name = "{name}"')
    text += "\n[evolution]\n" + "".join(f"{k} = {v}\n" for k, v in settings.items())
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def profile_of(path):
    with h5py.File(path, "r") as f:
        return f["state/profile"][...], int(f.attrs["passages_done"])


def sha(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def one_error_line(capsys):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("evolve: error: "), err
    return err[0]


def test_run_then_resume_is_bit_identical_to_one_run(tmp_path):
    case = write_case(tmp_path)
    a, b = tmp_path / "a.h5", tmp_path / "b.h5"
    assert main(["run", str(case), "-o", str(a), "--passes", "5", "--quiet"]) == 0
    assert main(["resume", str(a), "--passes", "5", "--quiet"]) == 0
    assert main(["run", str(case), "-o", str(b), "--passes", "10", "--quiet"]) == 0
    pa, na = profile_of(a)
    pb, nb = profile_of(b)
    assert na == nb == 10
    assert np.array_equal(pa, pb)
    p0 = open_run(a).profile
    assert not np.allclose(p0 - p0.mean(), 0)  # the profile did evolve
    with h5py.File(a) as fa, h5py.File(b) as fb:
        for name in ("passage", "traffic_index", "peak_force", "mean_wear", "non_hertzian",
                     "shape_increment"):
            assert np.array_equal(fa["summary"][name][...], fb["summary"][name][...])
        # the largest shape change per passage is recorded, and it is the profile's change
        inc = fa["summary/shape_increment"][...]
        snaps = fa["snapshots/profile"][...]
        step = np.diff(snaps, axis=0)  # two passages between snapshots
        assert np.all(inc > 0)
        assert np.max(np.abs(step - step.mean(axis=1, keepdims=True))) <= 2 * inc.max() * (1 + 1e-9)
        assert fa["summary/passage"].shape[0] == 10
        assert np.array_equal(fa["snapshots/passage"][...], [0, 2, 4, 6, 8, 10])
        assert np.array_equal(fa["snapshots/profile"][...], fb["snapshots/profile"][...])
        assert np.array_equal(fa["snapshots/profile"][-1], pa)
        assert fa["snapshots/band_level"].attrs["units"] == "dB re 1e-6 m"
        assert np.array_equal(fa["growth/rate"][...], fb["growth/rate"][...], equal_nan=True)
        assert np.isfinite(fa["growth/rate"][...]).any()
        assert fa.attrs["case_fingerprint"] == fb.attrs["case_fingerprint"]
        # axes are dimension scales, also after checkpoint copies
        assert fa["state/profile"].dims[0][0].name == "/grid/x"
        assert fa["snapshots/band_level"].dims[0][0].name == "/snapshots/passage"
        assert fa["snapshots/band_level"].dims[1][0].name == "/snapshots/band_centre"
        assert fa["summary/peak_force"].dims[0][0].name == "/summary/passage"
        rate = fa["growth/rate"][...]
        assert np.allclose(fa["growth/rate_per_real_passage"][...], rate / 20.0, equal_nan=True)
        assert fa.attrs["variant"] == "memo/memo"


def test_run_refuses_existing_file_unless_forced(tmp_path, capsys):
    case = write_case(tmp_path)
    out = tmp_path / "r.h5"
    out.write_bytes(b"precious")
    assert main(["run", str(case), "-o", str(out), "--passes", "2", "--quiet"]) == 2
    assert "exists" in one_error_line(capsys)
    assert out.read_bytes() == b"precious"
    assert main(["run", str(case), "-o", str(out), "--passes", "2", "--quiet", "--force"]) == 0
    assert profile_of(out)[1] == 2


def _wait_for_passages(path, at_least, proc, timeout=60.0):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if proc.poll() is not None:
            return None
        try:
            if profile_of(path)[1] >= at_least:
                return True
        except (OSError, KeyError):
            pass
        time.sleep(0.02)
    return False


def _start(case, out, passes):
    return subprocess.Popen([sys.executable, "-m", "evolve", "run", str(case), "-o", str(out),
                             "--passes", str(passes), "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=ROOT)


def test_sigkill_mid_run_then_resume_matches_uninterrupted(tmp_path):
    passes = 1200
    case = write_case(tmp_path, passes=passes, checkpoint_interval=20, snapshot_interval=300,
                      wear_scale=1.0)
    killed, ref = tmp_path / "killed.h5", tmp_path / "ref.h5"
    proc = _start(case, killed, passes)
    try:
        assert _wait_for_passages(killed, 100, proc), "run ended before it could be killed"
        time.sleep(0.1)
        proc.send_signal(signal.SIGKILL)
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
    state = open_run(killed)  # complete and verified, never half-written
    assert 100 <= state.passages_done < passes
    assert main(["resume", str(killed), "--quiet"]) == 0
    assert stale_temporaries(killed) == []  # a killed checkpoint's temporary is cleared
    assert main(["run", str(case), "-o", str(ref), "--quiet"]) == 0
    pk, nk = profile_of(killed)
    pr, nr = profile_of(ref)
    assert nk == nr == passes
    assert np.array_equal(pk, pr)
    with h5py.File(killed) as fk, h5py.File(ref) as fr:
        assert np.array_equal(fk["summary/passage"][...], np.arange(1, passes + 1))
        assert np.array_equal(fk["summary/mean_wear"][...], fr["summary/mean_wear"][...])


@pytest.mark.parametrize("signum, status", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_signal_writes_checkpoint_and_exit_status(tmp_path, signum, status):
    passes = 100000
    case = write_case(tmp_path, passes=passes, checkpoint_interval=50, snapshot_interval=1000,
                      wear_scale=1.0)
    out = tmp_path / "sig.h5"
    proc = _start(case, out, passes)
    try:
        assert _wait_for_passages(out, 50, proc)
        proc.send_signal(signum)
        proc.wait(30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == status
    state = open_run(out)
    assert 50 <= state.passages_done < passes
    with h5py.File(out) as f:
        assert f["summary/passage"].shape[0] == state.passages_done
    assert b"checkpoint" in proc.stderr.read()


def test_truncated_or_corrupt_file_is_reported_and_left_alone(tmp_path, capsys):
    case = write_case(tmp_path)
    good = tmp_path / "good.h5"
    assert main(["run", str(case), "-o", str(good), "--passes", "4", "--quiet"]) == 0
    size = good.stat().st_size

    truncated = tmp_path / "trunc.h5"
    truncated.write_bytes(good.read_bytes()[: size // 2])
    before = sha(truncated)
    assert main(["resume", str(truncated), "--passes", "2", "--quiet"]) == 2
    assert "truncated or corrupt" in one_error_line(capsys)
    assert main(["info", str(truncated)]) == 2
    one_error_line(capsys)
    assert sha(truncated) == before

    corrupt = tmp_path / "corrupt.h5"
    shutil.copy(good, corrupt)
    with h5py.File(corrupt, "r") as f:
        offset = f["state/profile"].id.get_chunk_info(0).byte_offset
    data = bytearray(corrupt.read_bytes())
    data[offset + 100: offset + 108] = b"\x00\x11\x22\x33\x44\x55\x66\x77"
    corrupt.write_bytes(bytes(data))
    before = sha(corrupt)
    assert main(["resume", str(corrupt), "--passes", "2", "--quiet"]) == 2
    assert "corrupt" in one_error_line(capsys)
    assert sha(corrupt) == before
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_resume_refuses_other_case_and_other_version(tmp_path, capsys):
    case = write_case(tmp_path)
    other = write_case(tmp_path, name="other", wear_scale=30.0)
    run = tmp_path / "r.h5"
    assert main(["run", str(case), "-o", str(run), "--passes", "2", "--quiet"]) == 0
    before = sha(run)
    assert main(["resume", str(run), "--case", str(other), "--quiet"]) == 2
    assert "not of" in one_error_line(capsys)
    assert sha(run) == before                  # the refused resume left the file alone
    assert main(["resume", str(run), "--case", str(case), "--passes", "1", "--quiet"]) == 0
    assert profile_of(run)[1] == 3

    versioned = tmp_path / "v.h5"
    shutil.copy(run, versioned)
    with h5py.File(versioned, "a") as f:
        f.attrs["evolve_version"] = "0.0.1"
    before = sha(versioned)
    assert main(["resume", str(versioned), "--passes", "1", "--quiet"]) == 2
    assert "written by evolve 0.0.1" in one_error_line(capsys)
    assert sha(versioned) == before

    edited = tmp_path / "e.h5"
    shutil.copy(run, edited)
    with h5py.File(edited, "a") as f:
        f.attrs["case_toml"] = f.attrs["case_toml"].replace("wear_scale = 20.0", "wear_scale = 21.0")
    assert main(["resume", str(edited), "--passes", "1", "--quiet"]) == 2
    assert "fingerprint" in one_error_line(capsys)
    del before


def test_info_and_plot(tmp_path, capsys):
    case = write_case(tmp_path)
    run = tmp_path / "r.h5"
    assert main(["run", str(case), "-o", str(run), "--passes", "4", "--quiet",
                 "--set", "evolution.wear_scale=25"]) == 0
    capsys.readouterr()
    assert main(["info", str(run), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    profile, _ = profile_of(run)
    assert info["passages_done"] == 4
    assert info["wear_scale"] == 25.0
    assert info["variant"] == "memo/memo"
    assert info["case_overrides"] == ["evolution.wear_scale=25"]
    assert info["profile_sha256"] == hashlib.sha256(profile.astype("<f8").tobytes()).hexdigest()
    assert info["profile_sha256_ok"] and info["run_time_s"] > 0
    assert main(["info", str(run)]) == 0
    assert "profile sha256" in capsys.readouterr().out
    out = tmp_path / "plots"
    assert main(["plot", str(run), "-o", str(out)]) == 0
    for name in ("profile.png", "spectrogram.png", "growth.png"):
        assert (out / name).stat().st_size > 1000
    assert main(["plot", str(run), "-o", str(tmp_path / "no" / "dir")]) == 2


def test_second_writer_is_refused(tmp_path, capsys):
    case = write_case(tmp_path)
    run = tmp_path / "r.h5"
    assert main(["run", str(case), "-o", str(run), "--passes", "2", "--quiet"]) == 0
    stale = tmp_path / ".r.h5.abc123.tmp"
    stale.write_bytes(b"half a checkpoint")
    with run_lock(run):
        before = sha(run)
        assert main(["resume", str(run), "--passes", "1", "--quiet"]) == 2
        assert "in use by another evolve process" in one_error_line(capsys)
        assert main(["run", str(case), "-o", str(run), "--force", "--quiet"]) == 2
        assert "in use" in one_error_line(capsys)
        assert sha(run) == before
    assert not stale.exists()  # removed under the lock
    assert main(["resume", str(run), "--passes", "1", "--quiet"]) == 0
    assert main(["resume", str(tmp_path / "none.h5")]) == 2
    assert "file not found" in one_error_line(capsys)
