"""config/rate_reference.yaml, merged over config/reproduction.yaml as its profile merges them: the campaign's
H = 0.038 m scenes (same names, same packings) at f_o = 0.01 s-1 and the campaign's strain and window, in their
own working directory."""
import math

import pytest
from snakemake.utils import update_config

import ringshear_workflow as rw
from conftest import ROOT, load_yaml

CAMPAIGN = ROOT / "config" / "reproduction.yaml"
OVERLAY = ROOT / "config" / "rate_reference.yaml"
PROFILE = ROOT / "profiles" / "rate_reference" / "profile.yaml"
HEIGHT = 0.038
#: snapshots in the campaign's window [2 s, 4 s] at 0.1 s
WINDOW_SNAPSHOTS = 21


@pytest.fixture(scope="module")
def configs():
    campaign = rw.validate_config(load_yaml(CAMPAIGN))
    merged = load_yaml(CAMPAIGN)
    update_config(merged, load_yaml(OVERLAY))          # as snakemake merges several --configfile
    return campaign, rw.validate_config(merged)


def _times(cfg, name):
    shear = rw.full_scene(cfg, name).shear
    return shear, cfg["analysis"]["t_start"], cfg["analysis"]["t_end"]


def test_the_profile_merges_the_overlay_over_the_campaign_in_its_own_directory():
    profile = load_yaml(PROFILE)
    assert profile["configfile"] == ["config/reproduction.yaml", "config/rate_reference.yaml"]
    assert profile["replace-workflow-config"] is True
    assert profile["directory"] == "results/rate_reference"            # not the campaign's results/


def test_the_scenes_are_the_campaigns_at_its_reference_height_with_its_packings(configs):
    campaign, merged = configs
    names = rw.scene_names(merged)
    assert names == [n for n in rw.scene_names(campaign) if rw.grid(campaign)[n][0] == HEIGHT]
    assert len(names) == 6 and {rw.grid(merged)[n][1] for n in names} == {0.0, 0.4}
    for name in names:
        assert rw.scene_json(merged, name, "prepare") == rw.scene_json(campaign, name, "prepare"), name
        assert rw.scene_json(merged, name, "shear") != rw.scene_json(campaign, name, "shear"), name


def test_the_rate_is_slower_at_the_same_strain_window_and_steps(configs):
    campaign, merged = configs
    for name in rw.scene_names(merged):
        slow, t0_slow, t1_slow = _times(merged, name)
        fast, t0_fast, t1_fast = _times(campaign, name)
        assert (slow.f_o, fast.f_o) == (0.01, 0.05)
        for a, b in ((slow.duration, fast.duration), (t0_slow, t0_fast), (t1_slow, t1_fast),
                     (slow.snapshot_interval, fast.snapshot_interval), (slow.energy_interval, fast.energy_interval),
                     (slow.checkpoint_interval, fast.checkpoint_interval)):
            assert slow.f_o * a == pytest.approx(fast.f_o * b, rel=1e-12)     # the same turns
        for shear, t0, t1 in ((slow, t0_slow, t1_slow), (fast, t0_fast, t1_fast)):
            assert round((t1 - t0) / shear.snapshot_interval) + 1 == WINDOW_SNAPSHOTS
        dt = rw.full_scene(merged, name).numerics.dt
        assert dt == rw.full_scene(campaign, name).numerics.dt == 2.0e-5
        for interval in (slow.duration, slow.snapshot_interval, slow.energy_interval, slow.checkpoint_interval,
                         t0_slow, t1_slow):
            steps = interval / dt
            assert math.isclose(steps, round(steps), rel_tol=0, abs_tol=1e-6), (name, interval)
