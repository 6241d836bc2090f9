"""Bad input raises the right exception with the CLI's message."""

import os

import pytest

import hmauv
import hmauv.gym

from conftest import REPO, scenario_text


def cli_message(p):
    assert p.returncode != 0
    return p.stderr.strip().removeprefix("hmauv: ")


def test_hierarchy():
    for e in (hmauv.InputError, hmauv.SetupError, hmauv.AllocationError, hmauv.RunError):
        assert issubclass(e, hmauv.HmauvError)
    assert issubclass(hmauv.HmauvError, Exception)


def test_missing_file(cli, tmp_path):
    missing = tmp_path / "missing.toml"
    msg = cli_message(cli("run", missing, "--out", tmp_path / "o", check=False))
    with pytest.raises(hmauv.InputError) as e:
        hmauv.load_scenario(missing)
    assert str(e.value) == msg
    with pytest.raises(hmauv.InputError):
        hmauv.load_vehicle(missing)
    with pytest.raises(hmauv.InputError):
        hmauv.load_sweep(missing)


def test_bad_field(cli, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(scenario_text(REPO, "spiral.toml").replace("dt_s = 0.001", "dt_s = -1.0"))
    msg = cli_message(cli("run", bad, "--out", tmp_path / "o", check=False))
    assert "dt_s" in msg
    with pytest.raises(hmauv.InputError) as e:
        hmauv.load_scenario(bad)
    assert str(e.value) == msg


def test_bad_vehicle(cli, tmp_path):
    v = tmp_path / "v.toml"
    v.write_text((REPO / "vehicles" / "hm_auv.toml").read_text().replace("mass_kg =", "mass_kg = -1.0 #"))
    msg = cli_message(cli("vehicle", "show", v, check=False))
    with pytest.raises(hmauv.InputError) as e:
        hmauv.load_vehicle(v)
    assert str(e.value) == msg


def test_run_error_message(cli, tmp_path):
    """A run that stops early: RunError with the CLI's line (file, time, state);
    the CLI adds what became of its output folder, which a Python run has not."""
    f = tmp_path / "tight.toml"
    f.write_text(scenario_text(REPO, "spiral.toml", max_position_error_m=0.001))
    msg = cli_message(cli("run", f, "--out", tmp_path / "o", check=False))
    assert "diverged" in msg
    with pytest.raises(hmauv.RunError) as e:
        hmauv.run(f)
    assert str(e.value) + "; the earlier result (if any) is kept" == msg


def test_bad_sweep(cli, tmp_path):
    text = (REPO / "sweeps" / "pid_coef_10pct_cgcb_5mm.toml").read_text()
    text = text.replace('scenario = "../scenarios/', f'scenario = "{REPO / "scenarios"}/')
    bad = tmp_path / "sweep.toml"
    bad.write_text(text.replace("[uncertainty]\n", "[uncertainty]\ndamping_rel = 5.0\n", 1)
                   if "damping_rel" not in text else
                   text.replace("damping_rel =", "damping_rel = 5.0 #", 1))
    msg = cli_message(cli("sweep", bad, "--out", tmp_path / "o", "--quiet", check=False))
    assert "damping_rel" in msg
    with pytest.raises(hmauv.InputError) as e:
        hmauv.load_sweep(bad)
    assert str(e.value) == msg
    with pytest.raises(hmauv.InputError) as e:
        hmauv.sweep(bad)
    assert str(e.value) == msg


def test_path_arguments_take_what_os_takes():
    """Every path argument takes str, bytes and os.PathLike, as the
    TypeError for any other type says ("expected str, bytes or os.PathLike
    object"), in the wrappers and in the extension's own classes alike.
    Catches run(b"...") refused as "'bytes' object is not an instance of
    'str'" while the other messages listed bytes as accepted."""
    spiral = REPO / "scenarios" / "spiral.toml"
    as_bytes = os.fsencode(spiral)
    assert hmauv.load_scenario(as_bytes).name == hmauv.load_scenario(spiral).name
    assert hmauv.Scenario.load(as_bytes).file == hmauv.Scenario.load(str(spiral)).file
    assert hmauv.load_vehicle(os.fsencode(REPO / "vehicles" / "hm_auv.toml")).mass_kg > 0
    assert hmauv.Vehicle.load(os.fsencode(REPO / "vehicles" / "hm_auv.toml")).mass_kg > 0
    sweep = REPO / "sweeps" / "pid_coef_10pct_cgcb_5mm.toml"
    assert hmauv.load_sweep(os.fsencode(sweep)).runs == hmauv.Sweep.load(sweep).runs
    assert hmauv.gym.HmauvEnv(scenario=as_bytes, duration_s=0.1).max_steps == 10
    # A missing file given as bytes: the usual InputError naming it.
    with pytest.raises(hmauv.InputError, match="missing.toml: cannot read"):
        hmauv.run(b"missing.toml")
    expected = "expected str, bytes or os.PathLike object, not int"
    for load in (hmauv.load_scenario, hmauv.Scenario.load, hmauv.Vehicle.load, hmauv.Sweep.load, hmauv.run):
        with pytest.raises(TypeError, match=expected):
            load(3)


def test_bundled_file_of_a_moved_checkout(monkeypatch, tmp_path):
    """The package finds its bundled files in the checkout it was built
    from; when that is gone, or lacks the file, or HMAUV_HOME lacks it,
    InputError says which, names the path, and how to pass a file instead.
    Catches the bare "cannot read" of a file the user never named."""
    monkeypatch.delenv("HMAUV_HOME", raising=False)
    gone = tmp_path / "gone"
    monkeypatch.setattr(hmauv._hmauv, "WORKSPACE_DIR", str(gone))
    with pytest.raises(hmauv.InputError) as e:
        hmauv.gym.HmauvEnv()
    msg = str(e.value)
    assert f"built from the checkout at {gone}, which is no longer there" in msg, msg
    assert "HmauvEnv(scenario=" in msg and "HMAUV_HOME" in msg and "\n" not in msg, msg
    monkeypatch.setattr(hmauv._hmauv, "WORKSPACE_DIR", str(tmp_path))
    with pytest.raises(hmauv.InputError, match=f"checkout at {tmp_path} .* has no scenarios/spiral.toml"):
        hmauv.data_path("scenarios", "spiral.toml")
    monkeypatch.setenv("HMAUV_HOME", str(tmp_path))
    with pytest.raises(hmauv.InputError, match=f"HMAUV_HOME = {tmp_path} has no scenarios/spiral.toml"):
        hmauv.gym.HmauvEnv()
    monkeypatch.setenv("HMAUV_HOME", str(REPO))
    assert hmauv.data_path("scenarios", "spiral.toml") == REPO / "scenarios" / "spiral.toml"
