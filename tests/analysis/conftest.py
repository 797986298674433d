import pytest

from observer.analysis.ride import Bike


@pytest.fixture(scope="session")
def bike():
    return Bike.load()
