"""Fixtures of the control tests: the toy law and its mode, registered for one test and removed after."""

import pytest
from toy_law import TOY_MODE, ToyLaw

from skills.control.registry import register_law, register_mode, unregister_law, unregister_mode


@pytest.fixture
def toy_law():
    """Registers `ToyLaw` and mode `toy`; the registry is as before once the test ends."""
    register_law(ToyLaw)
    register_mode(TOY_MODE)
    yield ToyLaw
    unregister_mode(TOY_MODE.name)
    unregister_law(ToyLaw.name)
