"""The plugin host: built-ins via entry points, failure isolation, in-process plugins."""

from __future__ import annotations

import typing
from importlib import metadata

import pytest

import vbench._host.plugins as plugins
import vbench.api as api
from vbench import hookimpl
from vbench._cli.cli import main
from vbench._host.plugins import load_registry
from vbench.api import ControllerRegistrar, NoParams
from vbench.errors import ComponentError

BUILT_INS = {"planar", "textures", "perturbations", "classic"}


def test_built_in_plugins_register_through_entry_points() -> None:
    registry = load_registry()
    assert set(registry.plugins) >= BUILT_INS
    assert registry.plugins["planar"].distribution == "vbench"
    assert "planar" in registry.names("backend")
    assert {"blur", "roll", "tilt", "pan"} <= set(registry.names("perturbation"))
    assert "random" in registry.names("controller")
    assert {"natural", "natural-holdout", "folder"} <= set(registry.names("texture_set"))
    assert {"serial", "process"} <= set(registry.names("executor"))
    assert registry.get("controller", "random").plugin == "classic"
    assert not registry.failures


class RaisingPlugin:
    __name__ = "raising"

    @staticmethod
    @hookimpl
    def vbench_register_controllers(register: ControllerRegistrar) -> None:
        raise RuntimeError("boom in registration")


class GoodPlugin:
    __name__ = "good"

    @staticmethod
    @hookimpl
    def vbench_register_controllers(register: ControllerRegistrar) -> None:
        register("still", lambda params, context: None, params=NoParams,
                 description="a controller registered in-process")


def test_a_plugin_whose_hook_raises_is_recorded_and_the_others_work() -> None:
    registry = load_registry([RaisingPlugin(), GoodPlugin()], entry_points=False)
    assert [(f.plugin, f.stage) for f in registry.failures] == [
        ("raising", "register controllers")]
    assert "boom in registration" in registry.failures[0].error
    assert registry.get("controller", "still").plugin == "good"


class EchoPlugin(GoodPlugin):
    __name__ = "echo"


def test_a_duplicate_registration_is_a_failure_of_the_second_plugin() -> None:
    registry = load_registry([GoodPlugin(), EchoPlugin()], entry_points=False)
    assert registry.names("controller") == ["still"]
    assert registry.get("controller", "still").plugin == "good"
    assert registry.failures[0].plugin == "echo"
    assert "already registered by plugin good" in registry.failures[0].error


def broken_entry_points(monkeypatch: pytest.MonkeyPatch) -> None:
    real = plugins._entry_points()
    broken = metadata.EntryPoint(name="broken", value="vbench_no_such_module", group="vbench")
    monkeypatch.setattr(plugins, "_entry_points", lambda: [*real, broken])
    monkeypatch.setattr(plugins, "_cached", {})


def test_a_plugin_that_fails_to_import_is_reported_by_name(
        monkeypatch: pytest.MonkeyPatch) -> None:
    broken_entry_points(monkeypatch)
    registry = load_registry()
    failure = registry.failures[0]
    assert failure.plugin == "broken" and failure.stage == "import"
    assert "ModuleNotFoundError" in failure.error and "vbench_no_such_module" in failure.error
    assert set(registry.plugins) >= BUILT_INS  # the others still load


def test_a_broken_plugin_does_not_break_unrelated_commands(
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    from support import SCENARIOS

    broken_entry_points(monkeypatch)
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    assert "failed plugin broken (import): ModuleNotFoundError" in out
    assert main(["validate", str(SCENARIOS / "smoke.toml")]) == 0
    capsys.readouterr()
    code = main(["validate", str(SCENARIOS / "smoke.toml"), "--set",
                 "controllers.random.name=broken-thing"])
    err = capsys.readouterr().err
    assert code == 2
    assert "unknown controller 'broken-thing'" in err
    assert "plugins that failed to load: broken (ModuleNotFoundError" in err
    assert "Traceback" not in err


def test_unknown_component_error_lists_what_is_available() -> None:
    registry = load_registry()
    with pytest.raises(ComponentError, match=r"did you mean 'tilt'\? \(available: blur, pan"):
        registry.get("perturbation", "tlt")


class WrongArguments:
    __name__ = "wrong"

    @staticmethod
    @hookimpl
    def vbench_register_controllers(registrar):  # type: ignore[no-untyped-def]
        registrar("x", None)


def test_a_plugin_with_a_malformed_hook_is_recorded_and_the_others_work() -> None:
    registry = load_registry([WrongArguments(), GoodPlugin()], entry_points=False)
    assert [(f.plugin, f.stage) for f in registry.failures] == [("wrong", "register")]
    assert "wrong" not in registry.plugins
    assert registry.get("controller", "still").plugin == "good"


def test_the_five_registrars_are_one_generic_registrar() -> None:
    kinds = {api.BackendRegistrar: (api.BackendContext, api.Backend),
             api.PerturbationRegistrar: (api.PerturbationContext, api.Perturbation),
             api.ControllerRegistrar: (api.ControllerContext, api.Controller),
             api.TextureSetRegistrar: (api.TextureSetContext, api.TextureSet),
             api.ExecutorRegistrar: (api.ExecutorContext, api.Executor)}
    for alias, arguments in kinds.items():
        assert typing.get_origin(alias) is api.Registrar and typing.get_args(alias) == arguments


class ArgumentForAController:
    __name__ = "argued"

    @staticmethod
    @hookimpl
    def vbench_register_controllers(register: ControllerRegistrar) -> None:
        register("argued", lambda params, context: None, params=NoParams, argument="path")


def test_only_a_texture_set_takes_an_argument() -> None:
    registry = load_registry([ArgumentForAController()], entry_points=False)
    assert [f.error for f in registry.failures] == [
        "ComponentError: plugin argued: controller 'argued': argument 'path' is not a field "
        "of NoParams"]
