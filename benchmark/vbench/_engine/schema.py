"""The scenario file schema: frozen pydantic models, unknown keys are errors.

Component ``params`` tables are left as dictionaries here; each plugin validates its
own (see :mod:`vbench._engine.scenario`).
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from vbench._engine.folder_names import NAME_PATTERN, FolderName

__all__ = ["NAME_PATTERN"]


class StrictModel(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ComponentConfig(StrictModel):
    """A plugin component by registered name, with its parameters."""

    name: str = Field(min_length=1)
    params: dict[str, Any] = Field(default_factory=dict)


class RampConfig(StrictModel):
    """A numeric parameter of an insult that grows linearly over training iterations:
    ``values[0]`` up to ``iterations[0]``, ``values[1]`` from ``iterations[1]`` on."""

    param: str = Field(min_length=1, description="the perturbation's parameter it sets")
    values: tuple[float, float] = Field(description="[start, end] values")
    iterations: tuple[int, int] = Field(description="[from, to] training iterations")

    @field_validator("iterations")
    @classmethod
    def _check_iterations(cls, value: tuple[int, int]) -> tuple[int, int]:
        first, last = value
        if not 0 <= first < last:
            raise ValueError(f"must satisfy 0 <= from < to, got {[first, last]}")
        return value

    def value_at(self, iteration: int | None) -> float:
        """The value at a training iteration (None: after training, the end value)."""
        start, end = self.values
        first, last = self.iterations
        if iteration is None or iteration >= last:
            return end
        if iteration <= first:
            return start
        return start + (end - start) * (iteration - first) / (last - first)


class PerturbationConfig(ComponentConfig):
    """A right-camera insult and its schedule: on from ``onset``, off from ``offset``,
    and optionally a parameter ramped over training (see docs/scenarios.md)."""

    onset: int = Field(0, ge=0, description="training iteration from which it acts")
    offset: int | None = Field(None, ge=1, description="training iteration from which it "
                                                       "no longer acts (None: never)")
    ramp: RampConfig | None = Field(None, description="a parameter that changes over training")


class ControllerConfig(ComponentConfig):
    """A controller to score; ``label`` tells two of the same plugin apart."""

    label: FolderName | None = None
    seeds: int | None = Field(None, ge=1, le=10_000,
                              description="runs per condition of this controller (default: "
                                          "the scenario's seeds), e.g. fewer for a baseline "
                                          "that does not learn")

    @property
    def display_label(self) -> str:
        return self.label or self.name


class TexturesConfig(StrictModel):
    """Texture sets: ``"name"``, ``"name:argument"`` (e.g. ``"folder:/data"``) or a table
    ``{ name = "folder", params = { path = "/data" } }``."""

    train: str | ComponentConfig = "natural"
    test: str | ComponentConfig = "natural-holdout"


#: Independent draws (the training phase, as the paper), or a cycle through a shuffled set.
TextureDraw = Literal["replacement", "cycle"]


class PhaseConfig(StrictModel):
    """A run of stimuli: a new depth and vergence reset every ``stimulus_period``."""

    iterations: int = Field(ge=1, le=100_000_000)
    stimulus_period: int = Field(10, ge=1, le=100_000)
    texture_period: int = Field(ge=1)
    depth_range: tuple[float, float] = (0.5, 2.0)
    initial_vergence: tuple[float, float] = (1.0, 16.0)
    integer_initial_vergence: bool = Field(
        True, description="reset to a whole number of degrees (the original code)")
    texture_draw: TextureDraw = Field(
        "replacement", description="how textures are drawn: 'replacement' (independent "
        "draws) or 'cycle' (through a shuffled set, every texture before any repeats)")

    @model_validator(mode="after")
    def _check(self) -> PhaseConfig:
        if self.texture_period % self.stimulus_period:
            raise ValueError(f"texture_period ({self.texture_period}) must be a multiple of "
                             f"stimulus_period ({self.stimulus_period})")
        if self.iterations < self.stimulus_period:
            raise ValueError("iterations must cover at least one stimulus_period")
        low, high = self.depth_range
        if not 0.0 < low <= high:
            raise ValueError(f"depth_range must satisfy 0 < min <= max, got {[low, high]}")
        low, high = self.initial_vergence
        if not low <= high:
            raise ValueError(f"initial_vergence must satisfy min <= max, got {[low, high]}")
        if self.integer_initial_vergence and int(high) < low:
            raise ValueError(f"initial_vergence {[low, high]} holds no whole degree")
        return self

    @property
    def stimuli(self) -> int:
        """How many stimuli the phase shows (the last one may be cut short)."""
        return -(-self.iterations // self.stimulus_period)

    @property
    def texture_draws(self) -> int:
        """How many textures the phase draws (one per ``texture_period``)."""
        return -(-self.stimuli // (self.texture_period // self.stimulus_period))


class TrainConfig(PhaseConfig):
    """Online learning (the paper's schedule, docs/model.md), scored by the AME of eq. 8."""

    enabled: bool = Field(True, description="train before the test (false: only test, e.g. a "
                                      "controller started from a stored state)")
    iterations: int = Field(100_000, ge=1, le=100_000_000)
    texture_period: int = Field(10, ge=1)
    ame_window: int = Field(500, ge=1, description="AME window in iterations (N of eq. 8)")
    tail_stimuli: int = Field(1000, ge=1, description="the last stimuli that tail_mean and "
                                                      "tail_median summarise")

    @model_validator(mode="after")
    def _check_window(self) -> TrainConfig:
        if self.ame_window % self.stimulus_period:
            raise ValueError(f"ame_window ({self.ame_window}) must be a multiple of "
                             f"stimulus_period ({self.stimulus_period})")
        return self


class EvalConfig(PhaseConfig):
    """The greedy test: frozen learning, held-out textures, the same sequence for all.
    Its textures cycle through the set, so a test long enough shows every one."""

    enabled: bool = True
    iterations: int = Field(1000, ge=1, le=100_000_000)
    texture_period: int = Field(200, ge=1)
    texture_draw: TextureDraw = "cycle"


class ProtocolConfig(StrictModel):
    train: TrainConfig = Field(default_factory=TrainConfig)
    test: EvalConfig = Field(default_factory=EvalConfig)

    @model_validator(mode="after")
    def _check_something_runs(self) -> ProtocolConfig:
        if not (self.train.enabled or self.test.enabled):
            raise ValueError("train.enabled and test.enabled are both false: nothing to run")
        return self


class ScenarioHeader(StrictModel):
    name: FolderName | None = None
    description: str = ""
    seeds: int = Field(1, ge=1, le=10_000, description="runs per condition and controller")
    seed: int = Field(0, ge=0, description="entropy of the scenario's SeedSequence")


class ScenarioDocument(StrictModel):
    """A whole scenario file."""

    scenario: ScenarioHeader = Field(default_factory=ScenarioHeader)
    backend: ComponentConfig = Field(default_factory=lambda: ComponentConfig(name="planar"))
    textures: TexturesConfig = Field(default_factory=TexturesConfig)
    protocol: ProtocolConfig = Field(default_factory=ProtocolConfig)
    perturbations: list[PerturbationConfig] = Field(default_factory=list)
    controllers: list[ControllerConfig] = Field(min_length=1)
    sweep: dict[str, Any] = Field(default_factory=dict)
    conditions: list[dict[str, Any]] = Field(default_factory=list)

    @model_validator(mode="after")
    def _unique_labels(self) -> ScenarioDocument:
        seen: set[str] = set()
        for controller in self.controllers:
            label = controller.display_label
            if label in seen:
                raise ValueError(f"two controllers are labelled '{label}'; give each a "
                                 f"distinct label")
            seen.add(label)
        return self


#: Top-level sections a ``[[conditions]]`` entry may override.
CONDITION_SECTIONS = ("backend", "textures", "protocol", "perturbations", "controllers")
