"""Shared pieces of the Python module's tests: the program (to compare against), the paper's
scenario's first trial, and plain CSV files as the command line reads them."""
import os
import pathlib
import subprocess

import numpy as np
import pytest

import mgtcal

HERE = pathlib.Path(__file__).resolve().parent
SMALL_SCENARIO = HERE / "small.yaml"


def cli(*args, exit_code=0):
    """Runs the mgtcal program (MGTCAL_EXE, set by CTest) and checks its exit code."""
    done = subprocess.run([os.environ["MGTCAL_EXE"], *map(str, args)], capture_output=True, text=True)
    assert done.returncode == exit_code, done.stderr
    return done


def cli_error(*args):
    """The message the program prints for bad input, without its "mgtcal: " (or "mgtcal: error: ") lead."""
    line = cli(*args, exit_code=2).stderr
    assert line.startswith("mgtcal: ") and line.endswith("\n"), line
    message = line[len("mgtcal: "):-1]
    return message[len("error: "):] if message.startswith("error: ") else message


def write_xyz(path, raw_nT):
    """A plain x,y,z CSV whose numbers read back to the same doubles (17 significant digits)."""
    np.savetxt(path, raw_nT, fmt="%.17g", delimiter=",", header="x_nT,y_nT,z_nT", comments="")
    return path


@pytest.fixture(scope="session")
def trial():
    """Trial 0 of the paper's scenario, seed 1 (what `mgtcal simulate` writes by default)."""
    return mgtcal.simulate()


@pytest.fixture(scope="session")
def trial_folder(trial, tmp_path_factory):
    folder = tmp_path_factory.mktemp("trial") / "dataset"
    trial.write(folder)
    return folder


def experiment(dataset, kind):
    return next(e for e in dataset.experiments if e["kind"] == kind)


@pytest.fixture(scope="session")
def readings(trial):
    """Sensor 1's raw readings of the intrinsic experiment and the mean scalar reference."""
    e = experiment(trial, "intrinsic")
    return e["raw_nT"][:, 0, :], float(np.mean(e["scalar_nT"]))
