"""``mpsframe validate``: the table, skipped cases, exit status, and the quick level."""

import math
from pathlib import Path

import pytest
import yaml

from mpsframe.cli import main
from mpsframe.study.validation import CASES, Row, format_table, run_validation

ROOT = Path(__file__).resolve().parents[1]


def test_list_names_every_case(capsys):
    assert main(["validate", "--list"]) == 0
    out = capsys.readouterr().out
    for c in CASES:
        assert c.name in out
    assert {"dam_break", "hydrostatic", "poiseuille", "bingham_poiseuille", "open_channel"} <= {c.name for c in CASES}


def test_tolerances_of_the_contract():
    by = {c.name: c for c in CASES}
    assert by["dam_break"].levels["full"].tolerance == 0.25
    assert by["dam_break"].levels["full"].overrides["scene.spacing"] == pytest.approx(0.05715 / 20)
    assert by["dam_break"].levels["quick"].tolerance >= 0.25
    assert by["hydrostatic"].levels["full"].tolerance == 0.03
    assert by["hydrostatic"].common["time.end"] == 1.0


def test_unknown_case_is_exit_2(capsys):
    assert main(["validate", "no_such_case"]) == 2
    assert "dam_break" in capsys.readouterr().err


def test_cases_without_a_config_are_skipped(tmp_path, capsys):
    rows = run_validation(configs_dir=tmp_path)
    assert [r.passed for r in rows] == [None] * len(CASES)
    assert main(["validate", "--configs", str(tmp_path), "-q"]) == 0
    out = capsys.readouterr().out
    assert "skipped" in out and "not found" in out


def test_numerical_failure_fails_the_case(tmp_path, capsys):
    raw = yaml.safe_load((ROOT / "configs" / "dam_break_wc.yaml").read_text())
    raw["pressure"]["sound_speed"] = 0.3  # far below the flow speed: fails within a few steps
    (tmp_path / "dam_break_wc.yaml").write_text(yaml.safe_dump(raw))
    assert main(["validate", "dam_break", "--quick", "--configs", str(tmp_path), "-q"]) == 1
    out = capsys.readouterr().out
    line = [l for l in out.splitlines() if l.startswith("dam_break ")][0]
    assert "FAIL" in line and "failed:" in line
    assert "0 passed, 1 failed, 0 skipped" in out


def test_table_columns():
    rows = [Row("dam_break", "front_rms", 0.123456, 0.3, True, 2.04, "10 across"),
            Row("poiseuille", "velocity_profile_error", math.nan, 0.1, None, math.nan, "configs/poiseuille.yaml not found")]
    text = format_table(rows).splitlines()
    assert text[0].split() == ["case", "metric", "value", "tolerance", "result", "wall", "[s]", "note"]
    assert "0.1235" in text[2] and "pass" in text[2] and "<= 0.3" in text[2] and "2.0" in text[2]
    assert "skipped" in text[3]


#: cases whose quick level takes minutes: run with --runslow
SLOW = {"open_channel"}

KNOWN_MISSES: dict = {}  # case -> reason, for a quick level that is known to miss (none at present)


@pytest.mark.validation
@pytest.mark.parametrize("case", [
    pytest.param(c.name, marks=([pytest.mark.xfail(reason=KNOWN_MISSES[c.name], strict=False)] if c.name in KNOWN_MISSES else [])
                 + ([pytest.mark.slow] if c.name in SLOW else []))
    for c in CASES])
def test_validate_quick_passes(case, capsys):
    """`mpsframe validate --quick CASE` (CI scale) passes for every case whose config exists."""
    if not (ROOT / "configs" / {c.name: c for c in CASES}[case].config).exists():
        pytest.skip(f"no config for {case} yet")
    code = main(["validate", "--quick", case, "-q"])
    out = capsys.readouterr().out
    print(out)
    assert code == 0, out
    assert "pass" in [l for l in out.splitlines() if l.startswith(case + " ")][0]
