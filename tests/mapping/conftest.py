"""Fixtures of the mapping tests."""

from __future__ import annotations

import pytest

from birs_core.bim.model import Building
from tests.mapping.buildings import small_building


@pytest.fixture(scope="session")
def building() -> Building:
    return small_building()
