"""The public API as a user meets it: a docstring on every public name (classes, functions,
their public methods and properties), type hints (``py.typed``), exceptions that are also the
matching builtins, and option structs that refuse unknown attributes."""

from __future__ import annotations

import enum
import inspect
import math
from pathlib import Path

import pytest

import ocean_nav as on

PUBLIC_MODULES = ("ocean_nav", "ocean_nav.env", "ocean_nav.arrays")


def public_objects():
    """(qualified name, object) of every public name and of the public members of public
    classes defined in the package."""
    import importlib

    seen = set()
    for module_name in PUBLIC_MODULES:
        module = importlib.import_module(module_name)
        names = getattr(module, "__all__", [n for n in vars(module) if not n.startswith("_")])
        for name in names:
            obj = getattr(module, name)
            if id(obj) in seen or not (inspect.isclass(obj) or inspect.isfunction(obj)):
                continue
            seen.add(id(obj))
            yield f"{module_name}.{name}", obj
            if inspect.isclass(obj) and not issubclass(obj, enum.Enum) and obj.__module__.startswith("ocean_nav"):
                # Members defined here or inherited from the package's own base classes.
                members = {}
                for base in reversed(obj.__mro__):
                    if base.__module__.startswith("ocean_nav"):
                        members.update(vars(base))
                for member_name, member in members.items():
                    if member_name.startswith("_"):
                        continue
                    if isinstance(member, (staticmethod, classmethod)):
                        member = member.__func__
                    if inspect.isfunction(member) or isinstance(member, property):
                        yield f"{module_name}.{name}.{member_name}", member


def test_every_public_name_has_a_docstring():
    objects = list(public_objects())
    assert len(objects) > 80
    missing = sorted(name for name, obj in objects if not (inspect.getdoc(obj) or "").strip())
    assert not missing, f"{len(missing)} public names without a docstring: {missing}"


def test_the_package_is_typed():
    package = Path(on.__file__).parent
    assert (package / "py.typed").is_file()
    for function in (on.rollout, on.step, on.step_batch, on.Field.sample, on.Field.from_arrays, on.mission_options):
        hints = inspect.signature(function)
        assert hints.return_annotation is not inspect.Signature.empty, function.__qualname__


def test_exceptions_are_also_the_matching_builtins():
    pairs = {
        on.OceanNavFileNotFoundError: FileNotFoundError,
        on.MissingVariableError: KeyError,
        on.InvalidArgumentError: ValueError,
        on.MalformedFileError: ValueError,
        on.GridMismatchError: ValueError,
        on.OnLandError: ValueError,
        on.OutsideDomainError: ValueError,
        on.UnsupportedError: ValueError,
        on.NullPointerError: ValueError,
        on.PanicError: RuntimeError,
        on.InternalError: RuntimeError,
        on.NotConvergedError: RuntimeError,
        on.RuntimeUnavailableError: RuntimeError,
    }
    for cls, builtin in pairs.items():
        assert issubclass(cls, on.OceanNavError) and issubclass(cls, builtin), cls
    with pytest.raises(FileNotFoundError) as caught:
        on.Field.load_netcdf("/nonexistent/ocean.nc")
    e = caught.value
    assert isinstance(e, on.OceanNavError) and e.status == on.Status.FILE_NOT_FOUND and "/nonexistent/ocean.nc" in str(e)
    import pickle

    again = pickle.loads(pickle.dumps(e))
    assert type(again) is type(e) and str(again) == str(e)


def test_option_structs_refuse_unknown_attributes():
    mission = on.mission_options()
    with pytest.raises(AttributeError, match="goal_x_m"):
        mission.goal_x = 4500.0  # the typo of the issue: 'did you mean goal_x_m?'
    mission.goal_x_m = 4500.0
    assert mission.goal_x_m == 4500.0
    for make in (on.analytic_options, on.glider_params, on.plan_options, on.netcdf_options, on.min_travel_time_options):
        options = make()
        with pytest.raises(AttributeError):
            options.no_such_option = 1
    with pytest.raises(TypeError):
        on.mission_options(goal_x=1.0)
    assert not math.isnan(mission.goal_x_m)
