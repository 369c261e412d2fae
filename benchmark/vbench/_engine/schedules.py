"""Insult schedules: when a perturbation acts (onset, offset) and how a ramp sets one of
its parameters over training (:class:`InsultSchedule`, the one type every stage uses:
the scenario file, the job, its stored form, the eyes and the recovery metrics); the
checks a scenario's schedules must pass.

The test phase sees each insult as training leaves it: on unless its offset came (an
offset always falls within training), a ramped parameter at its end value.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from pydantic import ValidationError

from vbench._engine.schema import PerturbationConfig, RampConfig, TrainConfig
from vbench._host.validation import describe_errors
from vbench.api import Params
from vbench.errors import ComponentError

if TYPE_CHECKING:
    from vbench._host.plugins import Registry

NUMERIC = (int, float)


@dataclass(frozen=True)
class InsultSchedule:
    """When a right-camera insult acts: from training iteration ``onset``, until
    ``offset`` (None: never removed), with one parameter ``ramp``-ed over training (None:
    constant)."""

    onset: int = 0
    offset: int | None = None
    ramp: RampConfig | None = None

    @classmethod
    def of(cls, insult: PerturbationConfig) -> InsultSchedule:
        """The schedule a scenario file's insult gives."""
        return cls(insult.onset, insult.offset, insult.ramp)

    @classmethod
    def from_json(cls, entry: dict[str, Any]) -> InsultSchedule:
        """From a stored form's ``onset``/``offset``/``ramp`` (absent: the default)."""
        ramp = entry.get("ramp")
        return cls(int(entry.get("onset", 0)), entry.get("offset"),
                   None if ramp is None else RampConfig.model_validate(ramp))

    def to_json(self) -> dict[str, Any]:
        """Every field, explicit (None as null)."""
        return {"onset": self.onset, "offset": self.offset,
                "ramp": None if self.ramp is None else self.ramp.model_dump(mode="json")}

    def acts_at(self, iteration: int | None) -> bool:
        """Whether it acts at a training iteration (None: the test, after training)."""
        if iteration is None:
            return self.offset is None
        return self.onset <= iteration and (self.offset is None or iteration < self.offset)

    @property
    def change_starts(self) -> int:
        """The first iteration at which it changes the images or starts to drift."""
        return self.onset if self.ramp is None else max(self.onset, self.ramp.iterations[0])

    @property
    def change_ends(self) -> int:
        """The iteration from which it keeps its final value."""
        return self.onset if self.ramp is None else max(self.onset, self.ramp.iterations[1])


def ramp_caster(model: type[Params], param: str) -> Callable[[float], float | int]:
    """How a ramp value becomes the parameter's type (an integer field is rounded)."""
    info = model.model_fields[param]
    return round if info.annotation is int else float


def ramped(params: Params, ramp: RampConfig, value: float) -> Params:
    """``params`` with the ramped parameter at ``value`` (both ends were validated)."""
    cast = ramp_caster(type(params), ramp.param)
    return params.model_copy(update={ramp.param: cast(value)})


def with_ramp_end(insult: PerturbationConfig) -> PerturbationConfig:
    """The insult with its ramped parameter set to the ramp's end value, so its plugin
    validates a whole parameter table (the job keeps the ramp beside it)."""
    if insult.ramp is None:
        return insult
    params = {**insult.params, insult.ramp.param: insult.ramp.values[1]}
    return insult.model_copy(update={"params": params})


def ramp_problems(registry: Registry, insult: PerturbationConfig,
                  location: str) -> list[str]:
    """What is wrong with an insult's ramp for its plugin's parameter model."""
    ramp = insult.ramp
    if ramp is None:
        return []
    try:
        model = registry.get("perturbation", insult.name).params
    except ComponentError:
        return []  # the unknown name is reported with the component
    fields = model.model_fields
    if ramp.param not in fields:
        return [f"{location}.ramp.param: '{ramp.param}' is not a parameter of this "
                f"perturbation (it has: {', '.join(sorted(fields)) or 'none'})"]
    if fields[ramp.param].annotation not in NUMERIC:
        return [f"{location}.ramp.param: '{ramp.param}' is not a number, so it cannot be "
                f"ramped"]
    if ramp.param in insult.params:
        return [f"{location}.params.{ramp.param}: set by {location}.ramp; leave it out of "
                f"params"]
    problems = []
    cast = ramp_caster(model, ramp.param)
    for index, value in enumerate(ramp.values):
        try:
            model.model_validate({**insult.params, ramp.param: cast(value)})
        except ValidationError as exc:
            for line in describe_errors(exc, model):
                key, message = line.split(": ", 1)
                if key == ramp.param:
                    problems.append(f"{location}.ramp.values.{index}: {message}")
    return problems


def timing_problems(insult: InsultSchedule, train: TrainConfig, location: str
                    ) -> list[str]:
    """Onset, offset and ramp iterations against the training phase."""
    if not train.enabled:
        return [f"{location}.{key}: has no effect without training (protocol.train.enabled "
                f"is false)" for key in ("offset", "ramp")
                if getattr(insult, key) is not None]
    end = train.iterations
    problems = []
    if insult.onset >= end:
        problems.append(f"{location}.onset: {insult.onset} is not before the end of training "
                        f"({end} iterations)")
    if insult.offset is not None:
        if insult.offset <= insult.onset:
            problems.append(f"{location}.offset: {insult.offset} must come after the onset "
                            f"({insult.onset})")
        elif insult.offset > end:
            problems.append(f"{location}.offset: {insult.offset} is after the end of "
                            f"training ({end} iterations)")
    if insult.ramp is not None and insult.ramp.iterations[1] > end:
        problems.append(f"{location}.ramp.iterations: the ramp ends at "
                        f"{insult.ramp.iterations[1]}, after the end of training ({end} "
                        f"iterations)")
    return problems


def change_points(schedules: Iterable[InsultSchedule], period: int, total: int) -> set[int]:
    """The training iterations at which the insults' state changes: onsets, offsets,
    and the start of every stimulus while a ramp moves (a ramp's value is updated per
    stimulus, so the changes are bounded by the stimuli and the eyes never change within
    one, but at an onset or offset)."""
    points: set[int] = set()
    for schedule in schedules:
        onset, offset, ramp = schedule.onset, schedule.offset, schedule.ramp
        points.add(onset)
        if offset is not None:
            points.add(offset)
        if ramp is not None:
            first, last = ramp.iterations
            start = (first // period + 1) * period
            points.update(range(start, min(total, last + period), period))
    return {point for point in points if 0 <= point < total}
