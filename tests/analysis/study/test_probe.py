"""The probe's calibrated prediction (analysis.study.probe) on synthetic rates, and the command's refusals."""
from __future__ import annotations

from pathlib import Path

import pytest

from analysis.study import probe
from ringshear_workflow.__main__ import main
from simcore.scene import load_scene

ROOT = Path(__file__).resolve().parents[3]
SCENE = {"name": "tiny", "geometry": {"R_i": 0.035, "R_s": 0.045, "R_o": 0.060, "wedge_angle_deg": 30.0},
         "filling": {"fill_height": 0.005, "seed": 1}, "shear": {"f_o": 1.0, "duration": 0.2},
         "preparation": {"max_time": 0.3, "dt_factor": 2.0}, "numerics": {"dt": 1.0e-5}}
RATES = {(True, 1): 4.0e6, (True, 2): 6.0e6, (False, 1): 1.0e7, (False, 2): 1.6e7}


def test_a_scene_is_predicted_at_the_probes_rate_for_its_friction_and_threads():
    scene = load_scene({**SCENE, "material": {"mu": 0.4}})
    settle, shear = probe.scene_steps(scene)
    w = probe.scene_wall(scene, RATES, threads=2)
    assert w["rate"] == 6.0e6 and w["shear"] == pytest.approx(shear / 6.0e6) and w["settle"] == settle / 6.0e6
    # every particle (mobile and glued) times duration / dt, and times max_time over the settling step
    assert shear / settle == pytest.approx((0.2 / 1.0e-5) / (0.3 / 2.0e-5))
    frictionless = load_scene({**SCENE, "material": {"mu": 0.0}})
    assert probe.scene_wall(frictionless, RATES, threads=1)["rate"] == 1.0e7
    # a thread count the probe did not time: its single-thread rate, no speed-up assumed
    assert probe.scene_wall(frictionless, RATES, threads=4)["rate"] == 1.0e7
    lines = probe.probe_lines(RATES, {"tiny": scene}, threads=2)
    assert "μ = 0.4, 2 threads: 6e+06 particle-steps/s" in lines[0] and lines[1].startswith("  tiny: settling")
    assert "(-10 % / +50 %)" in lines[1]


def test_predict_cost_refuses_a_bad_config_and_an_unknown_scene_before_it_probes(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("grid: {fill_height: [-1.0], mu: [0.0]}\n")
    assert main(["predict-cost", str(bad)]) == 2
    assert "fill_height" in capsys.readouterr().err
    assert main(["predict-cost", str(ROOT / "config" / "paper_reference.yaml"), "--scenes", "H9_mu0_s1"]) == 2
    err = capsys.readouterr().err
    assert "H9_mu0_s1" in err and "H0.0387_mu0_s1" in err
