"""Every bad input to ``mpsframe run`` is exit 2 and one line naming the key (or the
file), the value given and what is allowed: bad config files, an unwritable output
path, a water column that does not fit, a spacing that does not divide the lengths."""

import pytest

from mpsframe.cli import main
from tests.conftest import assert_one_line_exit_2

HERE = "configs/dam_break_wc.yaml"


def one_line(capsys, argv, *must):
    return assert_one_line_exit_2(capsys, argv, *must)


def test_binary_file_as_config(tmp_path, capsys):
    p = tmp_path / "blob.yaml"
    p.write_bytes(bytes(range(256)) * 4)
    one_line(capsys, ["run", str(p)], "blob.yaml", "not a text file")


def test_directory_as_config(tmp_path, capsys):
    one_line(capsys, ["run", str(tmp_path)], "is a directory")


def test_missing_config(tmp_path, capsys):
    one_line(capsys, ["run", str(tmp_path / "nope.yaml")], "nope.yaml", "does not exist")


@pytest.mark.parametrize("text", ["", "\n\n", "# only a comment\n"])
def test_empty_config_file_is_an_error(tmp_path, capsys, text):
    p = tmp_path / "empty.yaml"
    p.write_text(text)
    one_line(capsys, ["run", str(p), "--explain"], "empty.yaml", "is empty")


def test_yaml_syntax_error_is_one_line_with_its_place(tmp_path, capsys):
    p = tmp_path / "bad.yaml"
    p.write_text("scene:\n  name: [dam\n")
    one_line(capsys, ["run", str(p)], "bad.yaml", "not valid YAML", "line 3")


def test_config_that_is_not_a_mapping(tmp_path, capsys):
    p = tmp_path / "list.yaml"
    p.write_text("- a\n- b\n")
    one_line(capsys, ["run", str(p)], "expected a mapping")


@pytest.mark.parametrize("out, words", [("/nonexistent/dir/x.nc", ["output.path", "/nonexistent/dir", "does not exist"]),
                                        (".", ["output.path", "is a directory"])])
def test_unwritable_output(capsys, out, words):
    one_line(capsys, ["run", "--out", out, "--set", "time.end=0.001", "-q"], *words)


def test_column_taller_than_tank(capsys):
    one_line(capsys, ["run", HERE, "--set", "scene.column_height=0.5", "--explain"],
             "scene.column_height", "0.5", "scene.tank_height", "0.2286")


def test_column_wider_than_tank(capsys):
    err = one_line(capsys, ["run", HERE, "--set", "scene.column_width=0.5", "--explain"],
                   "scene.column_width", "0.5", "scene.tank_length")
    assert "whole number" not in err


def test_3d_tank_without_width(capsys):
    one_line(capsys, ["run", HERE, "--set", "scene.dim=3", "--explain"], "scene.tank_width", "given null", "scene.dim is 3")


def test_2d_tank_with_width(capsys):
    one_line(capsys, ["run", HERE, "--set", "scene.tank_width=0.1", "--explain"], "scene.tank_width", "given 0.1")


def test_spacing_that_does_not_divide_lists_the_nearest_that_do(capsys):
    err = one_line(capsys, ["run", HERE, "--set", "scene.spacing=0.003", "--explain"],
                   "scene.spacing", "0.003", "scene.column_width", "0.0028575 m (20 across", "19 across")
    # the spacings offered really fit
    for s in ("0.0028575", "0.00300789"):
        assert main(["run", HERE, "--set", f"scene.spacing={s}", "--explain"]) == 0
    assert "particles_across" in err


def test_particles_across_sets_the_spacing():
    from mpsframe.config import load_config, validate_config

    cfg = load_config(HERE, [("scene.particles_across", 10)])
    assert cfg.scene.spacing == pytest.approx(0.05715 / 10)
    again = validate_config(cfg.model_dump(mode="json"))  # the resolved config (restart) validates to the same
    assert again.scene.spacing == cfg.scene.spacing


def test_channel_spacing_message(capsys):
    one_line(capsys, ["run", "configs/poiseuille.yaml", "--set", "scene.spacing=0.0013", "--explain"],
             "scene.spacing", "0.0013", "spacings that divide every length")


@pytest.mark.parametrize("setting, key", [("kernel.name=[1]", "kernel.name"), ("scene.name={a: 1}", "scene.name"),
                                          ("probes=[{name: [1]}]", "probes.0.name")])
def test_component_name_of_the_wrong_type(capsys, setting, key):
    one_line(capsys, ["run", "--set", setting, "--explain"], key, "registered")


@pytest.mark.parametrize("setting, key", [("scene.slope=.nan", "scene.slope"), ("fluid.density=.inf", "fluid.density"),
                                          ("scene.spacing=.nan", "scene.spacing")])
def test_nan_and_inf_are_refused(capsys, setting, key):
    one_line(capsys, ["run", "--set", setting, "--explain"], key)


def test_channel_nan_body_force_is_refused(capsys):
    one_line(capsys, ["run", "configs/poiseuille.yaml", "--set", "scene.body_force=.nan", "--explain"], "scene.body_force")
