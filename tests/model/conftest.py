from pathlib import Path

import pytest

from observer.model.params import load_bike

HERE = Path(__file__).parent
ROOT = HERE.parents[1]


@pytest.fixture(scope="session")
def moto():
    return load_bike(HERE / "moto_fixture.yaml")


@pytest.fixture(scope="session")
def meijaard():
    return load_bike(ROOT / "configs/bikes/meijaard2007.yaml")
