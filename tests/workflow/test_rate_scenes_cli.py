"""``python -m ringshear_workflow rate-scenes``: the rate_scenes section beside models.json from two folders of
ensembles (the committed campaign's H = 38 mm ensembles as the fast rate, slow copies of them with known per-seed
shifts), models.json itself untouched, the slow ensembles copied; a pair that is not one scene is refused, naming
the file, and nothing is written."""
import json
import math
import shutil

import numpy as np
import pytest

from conftest import ROOT
from ringshear_workflow.__main__ import main

from analysis.ensemble import seed_subset
from analysis.files import open_output
from analysis.study import load_models

CAMPAIGN = ROOT / "reports" / "reproduction" / "data" / "ensemble"
ACCURACY = ROOT / "reports" / "accuracy" / "data"
#: the slow g2 per seed is the campaign's minus SHIFT[mu] + EPS[seed]
SHIFT = {"0": 0.05, "0.4": 0.02}
EPS = {1: 0.003, 2: -0.002, 3: 0.004}


def _slow_copy(src, dest, mu_name, **attrs):
    """The campaign's ensemble at f_o = 0.01 s-1, g2 moved by -(SHIFT + EPS), its seeds stored in another order."""
    ens = open_output(src, "ensemble")
    shift = np.array([SHIFT[mu_name] + EPS[int(s)] for s in ens["seed"].values])
    ens["g2_per_seed"] = ens["g2_per_seed"] - shift
    scene = json.loads(ens.attrs["scene"])
    scene["shear"]["f_o"] = 0.01
    # the campaign's strain at the slower rate: the window 2-4 s at 0.05 s-1 is 10-20 s at 0.01 s-1
    ens.attrs.update(scene=json.dumps(scene), Omega_o=2 * math.pi * 0.01, window_start=10.0, window_end=20.0,
                     **attrs)
    seed_subset(ens, [3, 1, 2]).to_netcdf(dest)


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    base = tmp_path_factory.mktemp("rate_scenes")
    slow, fast, acc = (base / n for n in ("slow", "fast", "accuracy"))
    for d in (slow, fast, acc):
        d.mkdir()
    for mu in SHIFT:
        shutil.copy2(CAMPAIGN / f"H0.038_mu{mu}.nc", fast)
        _slow_copy(CAMPAIGN / f"H0.038_mu{mu}.nc", slow / f"H0.038_mu{mu}.nc", mu)
    shutil.copy2(CAMPAIGN / "H0.009_mu0.nc", fast)         # only in one folder: no entry
    (base / "other_scene").mkdir()                         # another outer radius: not the same scene
    _slow_copy(CAMPAIGN / "H0.038_mu0.nc", base / "other_scene" / "H0.038_mu0.nc", "0", R_o=0.12)
    for name in ("models.json", "accuracy.nc"):
        shutil.copy2(ACCURACY / name, acc)
    return base


@pytest.fixture
def folders(made, tmp_path):
    shutil.copytree(made, tmp_path, dirs_exist_ok=True)
    return tmp_path / "slow", tmp_path / "fast", tmp_path / "accuracy" / "models.json", tmp_path / "copied"


def test_rate_scenes_adds_its_section_and_keeps_the_rest(folders):
    slow, fast, models, copied = folders
    before = models.read_text()
    args = ["rate-scenes", "--slow", str(slow), "--fast", str(fast), "--models", str(models), "--copy-to", str(copied)]
    assert main(args) == 0
    assert models.read_text() == before                           # models.json is not touched
    merged = load_models(models)
    assert {k: v for k, v in merged.items() if k != "rate_scenes"} == json.loads(before)
    section = merged["rate_scenes"]
    assert section == json.loads((models.parent / "rate_scenes.json").read_text())
    assert set(section["scenes"]) == {"H0.038_mu0", "H0.038_mu0.4", "H0.038_friction", "acc_rate"}
    eps = np.array([EPS[s] for s in (1, 2, 3)])
    for mu, name in ((0.0, "0"), (0.4, "0.4")):
        entry = section["scenes"][f"H0.038_mu{name}"]
        assert entry["mu"] == mu and entry["f_o"] == [0.01, 0.05] and entry["seeds"] == [1, 2, 3]
        (g2,) = entry["statistics"]["g2"]["ends"]
        assert g2["dev"] == pytest.approx(SHIFT[name] + eps.mean(), rel=1e-9)
        np.testing.assert_allclose(g2["per_seed"], SHIFT[name] + eps, rtol=1e-9)
        assert g2["dev_se"] == pytest.approx(eps.std(ddof=1) / math.sqrt(3), rel=1e-6)
        assert entry["statistics"]["nu"]["ends"][0]["dev"] == 0.0        # untouched: no bias
    (g2_friction,) = section["scenes"]["H0.038_friction"]["statistics"]["g2_friction"]["ends"]
    assert g2_friction["dev"] == pytest.approx(SHIFT["0.4"] - SHIFT["0"], rel=1e-9)
    assert section["scenes"]["acc_rate"]["variable"] == "I_band"
    for name in SHIFT:
        assert (copied / f"H0.038_mu{name}_fo0.01.nc").read_bytes() == (slow / f"H0.038_mu{name}.nc").read_bytes()
    assert not list(models.parent.glob("*.part")) and not list(copied.glob("*.part"))


def test_rate_scenes_refuses_another_scene_naming_the_file_and_writes_nothing(folders, capsys):
    slow, fast, models, copied = folders
    shutil.copy2(slow.parent / "other_scene" / "H0.038_mu0.nc", slow / "H0.038_mu0.nc")
    before = models.read_text()
    assert main(["rate-scenes", "--slow", str(slow), "--fast", str(fast), "--models", str(models),
                 "--copy-to", str(copied)]) == 2
    err = capsys.readouterr().err
    assert str(slow / "H0.038_mu0.nc") in err and "R_o = 0.12 against 0.11" in err
    assert models.read_text() == before and not copied.exists() and not (models.parent / "rate_scenes.json").exists()
    assert main(["rate-scenes", "--slow", str(slow), "--fast", str(fast), "--models", str(slow / "none.json")]) == 2
    assert "none.json: not found" in capsys.readouterr().err
