"""Vehicles, scenarios and sweeps built in memory (a notebook's study, no
file written) run as their files do: saved with save(dir), the CLI reruns
them to the same bits."""

import json
import subprocess
import tomllib

import numpy as np
import pytest

import hmauv

from conftest import REPO, cli_path


def bits(a):
    """float64 array as its bit patterns (NaN and −0.0 compared exactly)."""
    return np.asarray(a, dtype=np.float64).view(np.uint64)


def vehicle_dict():
    """vehicles/hm_auv.toml as a dict, 1 % heavier (so it is not the file's)."""
    with open(REPO / "vehicles" / "hm_auv.toml", "rb") as f:
        d = tomllib.load(f)
    d["rigid_body"]["mass_kg"] *= 1.01
    return d


def mission_dict(vehicle):
    """A short waypoint mission (three waypoints at 2 m depth, 12 s) under
    the corrected PID by pole placement, as scenarios/lawnmower_survey.toml."""
    return {
        "scenario": {
            "name": "notebook_mission",
            "description": "three waypoints, built in Python",
            "vehicle": vehicle,
            "duration_s": 12.0,
            "transient_s": 2.0,
        },
        "trajectory": {
            "kind": "waypoints",
            "speed_m_s": 0.5,
            "heading": "along_path",
            "waypoints": [
                {"position_m": [0.0, 0.0, 2.0]},
                {"position_m": [2.0, 0.0, 2.0]},
                {"position_m": [4.0, 1.0, 2.0]},
            ],
        },
        "simulation": {
            "integrator": "rk4",
            "dt_s": 0.001,
            "control_period_s": 0.01,
            "attitude": "euler",
            "initial": "at_rest",
        },
        "controller": {
            "kind": "pid",
            "law": "corrected",
            "derivative": "tracking",
            "anti_windup": "authority",
            "gains": {
                "source": "pole_placement",
                "omega_n_rad_s": 2.0,
                "zeta": 1.0,
                "integral_ratio": 5.0,
            },
        },
        "allocation": {"allocator": "exact", "actuators": "dynamic"},
    }


SWEEP = {
    "sweep": {"name": "notebook_sweep", "runs": 3, "seed": 11, "claim_threshold": 0.05},
    "uncertainty": {"thrust_time_constant_rel": 0.1, "thrust_limit_rel": 0.1, "cg_offset_m": 0.002},
}


def cli(*args, cwd):
    p = subprocess.run([str(cli_path()), *map(str, args)], cwd=cwd, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return p


def read_csv(path):
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    data = np.array([[float(v) for v in line.split(",")] for line in lines[1:]]).T
    return header, data


def test_notebook_study_equals_cli_on_saved_files(tmp_path, monkeypatch):
    """Builds a vehicle, a mission and a sweep from dicts alone, runs them,
    saves them, and reruns the saved files with the CLI: every time-series
    column, the whole summary.json and runs.csv must be the same bits/bytes.
    Catches a converter that rounds a float or drops a key (the vehicle's
    1 % heavier mass, the inline waypoints), a Vehicle object not held under
    the path the scenario names, a save that misses a held file, and a
    sweep whose base scenario is not the in-memory one."""
    monkeypatch.chdir(tmp_path)  # nothing may be read from or written here
    v = hmauv.Vehicle.from_dict(vehicle_dict(), name="hm_auv_heavier")
    assert v.mass_kg == vehicle_dict()["rigid_body"]["mass_kg"]
    sc = hmauv.Scenario.from_dict(mission_dict(v))
    sw = hmauv.Sweep.from_dict(SWEEP, scenario=sc)
    assert list(tmp_path.iterdir()) == []

    r = hmauv.run(sc)
    s = hmauv.sweep(sw)
    assert len(s.rows) == 3 and set(s.columns["status"]) == {"ok"}

    out = tmp_path / "study"
    scenario_path = sc.save(out)
    sweep_path = sw.save(out, overwrite=True)  # the scenario's files again
    assert sorted(p.name for p in out.iterdir()) == [
        "hm_auv_heavier.toml", "notebook_mission.toml", "notebook_sweep.toml"]
    assert (out / "hm_auv_heavier.toml").read_text() == v.to_toml()
    with pytest.raises(FileExistsError, match="notebook_mission.toml: exists"):
        sc.save(out)

    # The CLI from the folder the files are in: the summary's file names
    # are then the in-memory scenario's, relative to ".".
    cli("run", "notebook_mission.toml", "--out", tmp_path / "run", cwd=out)
    header, data = read_csv(tmp_path / "run" / "timeseries.csv")
    assert header == list(r.columns)
    for i, col in enumerate(header):
        assert np.array_equal(bits(r[col]), bits(data[i])), col
    assert r.summary == json.loads((tmp_path / "run" / "summary.json").read_text())
    assert scenario_path == str(out / "notebook_mission.toml")

    cli("sweep", "notebook_sweep.toml", "--out", tmp_path / "sweep", cwd=out)
    assert s.csv == (tmp_path / "sweep" / "runs.csv").read_text()
    assert sweep_path == str(out / "notebook_sweep.toml")

    # And loading the saved files gives the same texts back.
    assert hmauv.Scenario.load(scenario_path).to_toml() == sc.to_toml()
    assert hmauv.Sweep.load(sweep_path).to_toml() == sw.to_toml()


def test_in_memory_scenario_drives_the_environments():
    """An in-memory Scenario is taken by hmauv.gym's environments as a
    loaded one is (catches an environment that re-reads the scenario from
    its file name, which does not exist)."""
    gym = pytest.importorskip("hmauv.gym")
    sc = hmauv.Scenario.from_dict(mission_dict(hmauv.Vehicle.from_dict(vehicle_dict(), name="v1")))
    env = gym.HmauvEnv(scenario=sc)
    obs, _ = env.reset(seed=3)
    assert obs.shape == (env.obs_dim,)
    obs, *_ = env.step(np.zeros(env.act_dim))
    venv = gym.HmauvVectorEnv(2, scenario=sc, uncertainty=hmauv.Sweep.from_dict(SWEEP, scenario=sc))
    obs, _ = venv.reset(seed=3)
    assert obs.shape == (2, venv.obs_dim)


def test_files_argument_holds_a_vehicle_by_path(tmp_path):
    """`files` maps a relative path to a text or a Vehicle; the scenario
    names it by that path (catches a held path not joined to base_dir)."""
    v = hmauv.Vehicle.from_dict(vehicle_dict(), name="v2")
    d = mission_dict("vehicles/mine.toml")
    a = hmauv.Scenario.from_dict(d, files={"vehicles/mine.toml": v}, base_dir=tmp_path)
    b = hmauv.Scenario.from_dict(d, files={"vehicles/mine.toml": v.to_toml()}, base_dir=tmp_path)
    assert np.array_equal(bits(hmauv.run(a)["x"]), bits(hmauv.run(b)["x"]))
    a.save(tmp_path / "out")
    assert (tmp_path / "out" / "vehicles" / "mine.toml").read_text() == v.to_toml()
    with pytest.raises(ValueError, match="without '..'"):
        hmauv.Scenario.from_dict(d, files={"../mine.toml": v})


def test_bad_key_gives_the_files_message(tmp_path, monkeypatch):
    """A misspelt key or a refused value in a dict raises the InputError the
    same text in a file raises, naming the key (catches a dict checked by
    other code than a file's, or a message that loses the key)."""
    monkeypatch.chdir(tmp_path)
    for change, key in [
        (lambda d: d["rigid_body"].update(mass_kgg=1.0), "mass_kgg"),
        (lambda d: d["rigid_body"].update(mass_kg=-1.0), "rigid_body.mass_kg"),
        (lambda d: d["thrusters"]["thruster"][1].update(thrust_max_n=-5.0), "thrust_max_n"),
    ]:
        d = vehicle_dict()
        change(d)
        with pytest.raises(hmauv.InputError) as from_dict:
            hmauv.Vehicle.from_dict(d, name="bad")
        msg = str(from_dict.value)
        assert key in msg and "\n" not in msg and msg.startswith("bad.toml: "), msg
        # The same text as a file, named by a scenario (whose set-up checks
        # the thrusters as well as the parameters).
        (tmp_path / "bad.toml").write_text(hmauv.dict_to_toml(dict(d, vehicle={"name": "bad"})))
        with pytest.raises(hmauv.InputError) as from_file:
            hmauv.run(hmauv.Scenario.from_dict(mission_dict("bad.toml")))
        assert str(from_file.value) == msg

    d = mission_dict(hmauv.Vehicle.from_dict(vehicle_dict(), name="v3"))
    d["simulation"]["dt_ss"] = 0.001
    with pytest.raises(hmauv.InputError, match=r"^notebook_mission.toml: .*dt_ss"):
        hmauv.Scenario.from_dict(d)
    d = mission_dict("v.toml")
    d["simulation"]["dt_s"] = None
    with pytest.raises(TypeError, match=r"^simulation.dt_s: .*NoneType"):
        hmauv.Scenario.from_dict(d)
    d["simulation"]["dt_s"] = {1: 2}
    with pytest.raises(TypeError, match=r"^simulation.dt_s: a table's keys must be str"):
        hmauv.Scenario.from_dict(d)
    d["simulation"]["dt_s"] = 2**64
    with pytest.raises(TypeError, match=r"^simulation.dt_s: .* \(64-bit"):
        hmauv.Scenario.from_dict(d)


def test_a_dict_that_holds_itself_is_refused():
    """A dict that holds itself (or nests deeper than any file) raises
    TypeError naming the key path, instead of recursing until the stack
    overflows and the interpreter aborts."""
    d = {"scenario": {"name": "loop"}}
    d["scenario"]["again"] = d
    with pytest.raises(TypeError, match="nested deeper than 64"):
        hmauv.dict_to_toml(d)
    deep = {"a": []}
    inner = deep["a"]
    for _ in range(100):
        inner.append([])
        inner = inner[0]
    with pytest.raises(TypeError, match=r"a\[0\]\[0\]"):
        hmauv.Scenario.from_dict(deep)


def test_save_writes_only_regular_files(tmp_path):
    """save(dir, overwrite=True) replaces a regular file but never writes
    through a link (the file it points to keeps its text) nor into a fifo
    (which would block); a dir that is a file is refused as not a folder."""
    import os

    sc = hmauv.load_scenario(REPO / "scenarios" / "step_yaw.toml")
    name = "step_yaw.toml"
    target = tmp_path / "precious.txt"
    target.write_text("precious")
    linked = tmp_path / "linked"
    linked.mkdir()
    os.symlink(target, linked / name)
    with pytest.raises(OSError, match="link"):
        sc.save(linked, overwrite=True)
    assert target.read_text() == "precious"
    fifo_dir = tmp_path / "fifo"
    fifo_dir.mkdir()
    os.mkfifo(fifo_dir / name)
    with pytest.raises(OSError, match="fifo"):
        sc.save(fifo_dir, overwrite=True)
    plain = tmp_path / "plain"
    plain.mkdir()
    (plain / name).write_text("old")
    sc.save(plain, overwrite=True)
    assert (plain / name).read_text() == sc.to_toml()
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    with pytest.raises(NotADirectoryError, match="not a folder"):
        sc.save(a_file)
