"""The engine's thread environment: set where the user has not chosen, never over the user's choice."""
import os

from simcore.threads import THREAD_ENVIRONMENT, use_thread_environment


def test_thread_environment_is_a_default_not_an_override(monkeypatch):
    assert THREAD_ENVIRONMENT == {"OMP_WAIT_POLICY": "passive"}
    monkeypatch.delenv("OMP_WAIT_POLICY", raising=False)
    assert use_thread_environment() == {"OMP_WAIT_POLICY": "passive"} and os.environ["OMP_WAIT_POLICY"] == "passive"
    monkeypatch.setenv("OMP_WAIT_POLICY", "active")
    assert use_thread_environment() == {"OMP_WAIT_POLICY": "active"}
