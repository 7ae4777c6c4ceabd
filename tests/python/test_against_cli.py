"""The module gives what the command line gives on the same data: both call the same C++
functions on bit-identical inputs (files hold numbers in round-trip form), so the answers are
compared for equality, not within a tolerance."""
import json

import numpy as np

import mgtcal
from conftest import SMALL_SCENARIO, cli, write_xyz


def test_field_is_the_field_command():
    printed = json.loads(cli("field", "--lat", 30.95, "--lon", 113.55, "--height", 50, "--date", "2025-07-01").stdout)
    f = mgtcal.field(30.95, 113.55, 50, "2025-07-01")
    assert list(f["B_enu_nT"]) == [printed["east_nT"], printed["north_nT"], printed["up_nT"]]
    assert (f["F_nT"], f["I_deg"], f["D_deg"]) == (printed["F_nT"], printed["I_deg"], printed["D_deg"])


def test_simulate_writes_what_the_simulate_command_writes(trial_folder, tmp_path):
    cli("simulate", "--out", tmp_path / "cli")
    names = sorted(p.name for p in trial_folder.iterdir())
    assert names == sorted(p.name for p in (tmp_path / "cli").iterdir())
    for name in names:
        assert (trial_folder / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name


def test_simulate_takes_the_trial_run_scores(tmp_path):
    mgtcal.simulate(SMALL_SCENARIO, point=1, trial=2).write(tmp_path / "py")
    cli("simulate", "--scenario", SMALL_SCENARIO, "--point", 1, "--trial", 2, "--out", tmp_path / "cli")
    for path in (tmp_path / "py").iterdir():
        assert path.read_bytes() == (tmp_path / "cli" / path.name).read_bytes(), path.name


def test_read_dataset_round_trips(trial, trial_folder, tmp_path):
    mgtcal.read_dataset(trial_folder).write(tmp_path / "again")
    for path in trial_folder.iterdir():
        assert path.read_bytes() == (tmp_path / "again" / path.name).read_bytes(), path.name


def test_calibrate_intrinsic_is_calibrate_on_a_plain_csv(readings, tmp_path):
    raw_nT, F_nT = readings
    # The gyro-aided methods need time stamps and rates, which a plain x, y, z table does not have
    # (test_estimators.py calls them with rates).
    for method in [m for m in mgtcal.estimator_names()["intrinsic"] if not m.startswith("gyro_")]:
        printed = json.loads(cli("calibrate", write_xyz(tmp_path / "readings.csv", raw_nT), "--intrinsic", method,
                                 "--field-magnitude", repr(F_nT)).stdout)
        r = mgtcal.calibrate_intrinsic(raw_nT, field_magnitude_nT=F_nT, method=method)
        solve = printed["stages"]["intrinsic"]["sensors"][0]
        assert r["status"] == solve["status"] == "Converged", method
        assert r["Q"].tolist() == printed["sensors"][0]["Q"], method
        assert r["h_nT"].tolist() == printed["sensors"][0]["h"], method
        assert (r["reason"], r["iterations"], r["final_cost"]) == (solve["reason"], solve["iterations"],
                                                                  solve["final_cost"]), method
        if r["covariance"] is None:
            assert "parameter_sd" not in solve, method
        else:
            assert np.sqrt(np.diag(r["covariance"])).tolist() == solve["parameter_sd"], method


def test_calibrate_is_calibrate_on_a_dataset_folder(trial, trial_folder):
    site = dict(lat_deg=30.95, lon_deg=113.55, height_m=50, date="2025.5")
    printed = json.loads(cli("calibrate", trial_folder, "--intrinsic", "ml", "--inter", "kabsch", "--ins",
                             "wahba_known_field", "--lat", 30.95, "--lon", 113.55, "--height", 50, "--date",
                             "2025.5").stdout)
    for data in (trial, trial_folder, str(trial_folder)):
        r = mgtcal.calibrate(data, intrinsic="ml", inter_sensor="kabsch", ins="wahba_known_field", **site)
        assert r["usable"]
        for sensor, expected in zip(r["calibration"]["sensors"], printed["sensors"]):
            assert sensor["Q"].tolist() == expected["Q"] and sensor["h"].tolist() == expected["h"]
            assert sensor["R_inter"].tolist() == expected["R_inter"]
        assert r["calibration"]["R_ins"].tolist() == printed["R_ins"]
        assert r["ins"]["iterations"] == printed["stages"]["ins"]["solve"]["iterations"]


def test_apply_is_the_apply_command(trial, trial_folder, readings, tmp_path):
    calibration = mgtcal.calibrate(trial)["calibration"]
    with open(tmp_path / "calibration.json", "w") as f:
        json.dump(calibration, f, default=lambda a: a.tolist())
    raw_nT = readings[0]
    cli("apply", tmp_path / "calibration.json", write_xyz(tmp_path / "raw.csv", raw_nT), "--frame", "array",
        "--sensor", 1, "--out", tmp_path / "cli.csv")
    expected = np.loadtxt(tmp_path / "cli.csv", delimiter=",", skiprows=1)
    for c in (calibration, tmp_path / "calibration.json"):
        assert np.array_equal(mgtcal.apply(c, raw_nT, frame="array", sensor=1), expected)
    assert np.array_equal(mgtcal.apply(calibration, tmp_path / "raw.csv", frame="array"), expected)

    cli("apply", tmp_path / "calibration.json", trial_folder, "--frame", "nav", "--out", tmp_path / "cli")
    mgtcal.apply(calibration, trial, frame="nav").write(tmp_path / "py")
    for path in (tmp_path / "cli").iterdir():
        assert path.read_bytes() == (tmp_path / "py" / path.name).read_bytes(), path.name


def test_run_writes_what_the_sweep_command_writes(tmp_path):
    records = mgtcal.run(SMALL_SCENARIO, threads=2, out=tmp_path / "py", sweep=True)
    cli("sweep", SMALL_SCENARIO, "--threads", 2, "--quiet", "--out", tmp_path / "cli")
    for name in ("summary.csv", "failures.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    lines = (tmp_path / "cli" / "summary.csv").read_text().splitlines()
    assert len(records) == len(lines) - 1
    assert list(records[0]) == lines[0].split(",")
    assert {r["fluxgates.noise_nT"] for r in records} == {0.5, 2}
    assert all(isinstance(r["trials"], int) and r["trials"] == 3 for r in records)
