"""analysis.study.validation: a planned run's record judges wall time and deviations as stated, and tabulates."""
import json

from analysis.study.validation import read_records, validation_record, validation_table

PREDICTION = {"command": "python -m ringshear_workflow plan --tolerance R_c=2mm", "settings": {"f_o": 0.1},
              "seeds": 3, "tolerances": {"R_c": 0.002, "mu_eff": 0.04}, "wall_s": 100.0,
              "predictions": {"R_c": [0.001, 0.0002], "mu_eff": [0.01, 0.005]}}


def deviations(r_c, mu_eff):
    return {q: {"paired": [d, 0.0], "rate_offset": [0.0, 0.0], "deviation": [d, 0.001], "n": 3}
            for q, d in (("R_c", r_c), ("mu_eff", mu_eff))}


def test_a_miss_is_a_miss():
    ok = validation_record("loose", PREDICTION, 119.0, (1.0, 1.5), 2, deviations(-0.0019, 0.03))
    assert ok["wall_within_20_percent"] and ok["within_tolerance"] == {"R_c": True, "mu_eff": True}
    assert ok["measured"]["load_average"] == [1.0, 1.5] and ok["predicted"]["deviations"] == PREDICTION["predictions"]
    miss = validation_record("tight", PREDICTION, 121.0, (1.0, 1.0), 2, deviations(0.0021, -0.05))
    assert not miss["wall_within_20_percent"] and miss["within_tolerance"] == {"R_c": False, "mu_eff": False}


def test_records_are_named_by_round_and_tabulated(tmp_path):
    record = validation_record("loose", PREDICTION, 90.0, (0.5, 0.7), 2, deviations(0.0005, 0.01))
    (tmp_path / "validation_loose.json").write_text(json.dumps(record))
    (tmp_path / "round1_validation_loose.json").write_text(json.dumps(record))
    records = read_records(tmp_path)
    assert [r["name"] for r in records] == ["round1_loose", "final_loose"]
    table = validation_table(records)
    assert "| final_loose | wall time | ±20 % | 100 s | 90 s (ratio 0.90, load 0.5) | yes |" in table
    assert "| final_loose | R_c | 2 mm | +1 ± 0.2 mm | +0.5 ± 1 mm | yes |" in table
