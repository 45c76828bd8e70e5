import warnings

import pytest

from tdsuspension.errors import ParameterError
from tdsuspension.models import load_model
from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension.plant import as_plant
from tdsuspension._deprecation import module_getattr


def test_as_plant_passes_a_plant_and_unwraps_an_adapter():
    plant = load_model("half-car")
    assert as_plant(plant) is plant
    model = VehicleModel()
    unwrapped = as_plant(model)
    assert unwrapped is model.plant
    assert unwrapped.matrices.M.shape == (3, 3)


@pytest.mark.parametrize("bad", [None, 3.0, "half-car", object()])
def test_as_plant_refuses_other_objects_naming_the_argument(bad):
    with pytest.raises(ParameterError, match=r"^vehicle = .* is not allowed: must be a Plant") as err:
        as_plant(bad, argument="vehicle")
    assert err.value.parameter == "vehicle"


def test_module_getattr_warns_with_the_new_path():
    get = module_getattr("tdsuspension.old", {"Plant": "tdsuspension.plant:Plant"})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        from tdsuspension.plant import Plant
        assert get("Plant") is Plant
    assert [str(w.message) for w in caught] == [
        "tdsuspension.old.Plant is deprecated and will be removed in the next release: use tdsuspension.plant.Plant"]
    assert all(w.category is DeprecationWarning for w in caught)
    with pytest.raises(AttributeError):
        get("Nothing")
