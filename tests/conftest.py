import os

import pytest

os.environ.setdefault("NUMBA_NUM_THREADS", "1")


def pytest_addoption(parser):
    parser.addoption("--runslow", action="store_true", default=False, help="run fine-resolution validation")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--runslow"):
        return
    skip = pytest.mark.skip(reason="fine-resolution run: use --runslow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(scope="session")
def registry():
    from mpsframe.plugins import get_registry

    return get_registry()


def run(overrides, tmp_path, name="out.nc", config=None):
    """Run a config with dotted overrides; return (result, xarray dataset)."""

    from mpsframe.config import load_config
    from mpsframe.io.reader import load_output
    from mpsframe.simulation import Simulation

    cfg = load_config(config, list(overrides.items()) + [("output.progress", False)])
    path = tmp_path / name
    res = Simulation(cfg).run(path=path, progress=False)
    return res, load_output(path)


def assert_one_line_exit_2(capsys, argv, *must):
    """Run the CLI with ``argv``: exit 2 and one stderr line without a traceback or pydantic's
    prefix, containing each of ``must``; returns the line."""
    from mpsframe.cli import main

    rc = main(argv)
    err = capsys.readouterr().err.strip()
    assert rc == 2, err
    assert err.count("\n") == 0 and "Traceback" not in err and "Value error" not in err, err
    for word in must:
        assert word in err, err
    return err
