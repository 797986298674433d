import pytest

from observer.config import config_path, load_yaml
from observer.forces import BikeForces


@pytest.fixture(scope="session")
def cbr_path():
    return config_path("bikes", "cbr600rr.yaml")


@pytest.fixture(scope="session")
def cbr_node(cbr_path):
    return load_yaml(cbr_path)


@pytest.fixture(scope="session")
def bike(cbr_node):
    return BikeForces.from_config(cbr_node)
