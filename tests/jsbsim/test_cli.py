"""``envcore fly`` and ``envcore fly-compare`` end to end (short flights)."""
from __future__ import annotations

import json

import pytest

from envcli import main


def test_fly_local_writes_log_summary_and_plots(tmp_path, capsys):
    out = tmp_path / "fly"
    assert main(["fly", "--local", "--end", "70", "--out", str(out), "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "J2461 in environment 'default' (local)" in text
    assert "max q" in text and "MECO" in text and "apogee" in text
    for name in ("flight.csv", "summary.json", "flight.png", "altitude.png", "velocity.png",
                 "mach.png", "qbar.png"):
        assert (out / name).is_file(), name
    doc = json.loads((out / "summary.json").read_text())
    assert doc["completed"] and doc["steps"] == 8400
    assert 55 < doc["summary"]["max_q_t_s"] < 68
    assert doc["environment"]["environment"] == "default"
    head = (out / "flight.csv").read_text().splitlines()[:12]
    assert any(line.startswith("# jsbsim_earth_angle_at_t0_rad:") for line in head)


def test_fly_remote_and_a_missing_service(live, tmp_path, capsys):
    out = tmp_path / "remote"
    assert main(["fly", "--server", live.url, "--end", "5", "--out", str(out),
                 "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert f"service {live.url}" in text and "scene: 51 states sent" in text
    code = main(["fly", "--server", "http://127.0.0.1:9", "--end", "5", "--out",
                 str(tmp_path / "none"), "--no-progress"])
    assert code == 3
    err = capsys.readouterr().err
    assert "not reachable" in err and "--local" in err


def test_fly_compare_local(tmp_path, capsys):
    out = tmp_path / "cmp"
    assert main(["fly-compare", "--local", "--models", "isa3,us76", "--end", "40", "--batch",
                 "8", "--out", str(out), "--no-progress"]) == 0
    assert (out / "figure8.png").stat().st_size > 50000
    rows = (out / "compare.csv").read_text().splitlines()
    assert rows[0].startswith("model,max_q_Pa") and len(rows) == 3


def test_fly_rejects_conflicting_modes():
    with pytest.raises(SystemExit):
        main(["fly", "--local", "--server", "http://x"])
