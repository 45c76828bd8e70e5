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


def test_as_plant_shows_a_plain_value_and_hints_at_a_preset_name():
    with pytest.raises(ParameterError, match=r"^plant = None is not allowed: must be a Plant \(tdsuspension.Plant"):
        as_plant(None)
    with pytest.raises(ParameterError, match=r"^plant = 'half-car' is not allowed: must be a Plant; for the "
                                             r"preset, tdsuspension.load_model\('half-car'\)$"):
        as_plant("half-car")
    with pytest.raises(ParameterError, match=r"^plant = 3.0 is not allowed"):
        as_plant(3.0)
    with pytest.raises(ParameterError, match=r"^plant = dict is not allowed"):
        as_plant({"m": 1.0})


def test_call_moved_warns_and_calls_the_replacement():
    from tdsuspension._deprecation import call_moved

    with pytest.warns(DeprecationWarning, match=r"^old\.f is deprecated .*: use tdsuspension.plant.as_plant$"):
        plant = call_moved("old.f", "tdsuspension.plant:as_plant", load_model("quarter-car"), argument="x")
    assert plant.name == "quarter-car"
