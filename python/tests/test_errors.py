"""Bad input raises the right exception with the CLI's message."""

import pytest

import hmauv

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
    """A run that stops early: RunError with the CLI's line (file, time, state)."""
    f = tmp_path / "tight.toml"
    f.write_text(scenario_text(REPO, "spiral.toml", max_position_error_m=0.001))
    msg = cli_message(cli("run", f, "--out", tmp_path / "o", check=False))
    assert "diverged" in msg
    with pytest.raises(hmauv.RunError) as e:
        hmauv.run(f)
    assert str(e.value) == msg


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
