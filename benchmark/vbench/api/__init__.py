"""The contract between the vbench core and its plugins.

A plugin implements one of the components (:class:`Backend`, :class:`Perturbation`,
:class:`Controller`, a :class:`TextureSet` factory, an :class:`Executor`), describes its
parameters as a :class:`Params` model, and registers a factory ``factory(params,
context)`` through a registration hook (:mod:`vbench.hookspecs`) with the
:class:`Registrar` of its kind. What a controller ever sees is a :class:`StereoFrame`;
the ground truth stays with the protocol.

Every name is importable from here; each lives in one small module:
``vbench.api.frames`` (frames, textures, the gaze's first hit), ``vbench.api.params``
(parameter models), ``vbench.api.components`` (backend, perturbation, controller),
``vbench.api.executor`` (executors and job outcomes), ``vbench.api.contexts`` (what a
factory gets besides its parameters) and ``vbench.api.registrar`` (the ``register``
callback). Besides the contract a plugin may use :mod:`vbench.scene` (scenes of objects),
the helpers of :mod:`vbench.imaging` and :mod:`vbench.geometry`, and test itself with
:mod:`vbench.testing`.
"""

from __future__ import annotations

from vbench.api.components import (
    COMMAND_PROBE,
    PAPER_ACTIONS_DEG,
    Backend,
    Controller,
    Perturbation,
)
from vbench.api.contexts import (
    BackendContext,
    ControllerContext,
    ExecutorContext,
    PerturbationContext,
    TextureResolver,
    TextureSetContext,
    no_texture_sets,
)
from vbench.api.executor import (
    THREAD_VARIABLES,
    Executor,
    JobOutcome,
    JobReporter,
    JobT,
    ProgressSink,
    RunnableJob,
)
from vbench.api.frames import Eye, GazeHit, StereoFrame, Texture, TextureSet
from vbench.api.params import AddedLater, NoParams, Params, StartsFrom
from vbench.api.registrar import (
    BackendRegistrar,
    ControllerRegistrar,
    ExecutorRegistrar,
    PerturbationRegistrar,
    Registrar,
    TextureSetRegistrar,
)
from vbench.errors import ComponentError, VbenchError
from vbench.geometry import Box, CameraModel
from vbench.numerics import pinned_variables

__all__ = [
    "COMMAND_PROBE",
    "PAPER_ACTIONS_DEG",
    "THREAD_VARIABLES",
    "AddedLater",
    "Backend",
    "BackendContext",
    "BackendRegistrar",
    "Box",
    "CameraModel",
    "ComponentError",
    "Controller",
    "ControllerContext",
    "ControllerRegistrar",
    "Executor",
    "ExecutorContext",
    "ExecutorRegistrar",
    "Eye",
    "GazeHit",
    "JobOutcome",
    "JobReporter",
    "JobT",
    "NoParams",
    "Params",
    "Perturbation",
    "PerturbationContext",
    "PerturbationRegistrar",
    "ProgressSink",
    "Registrar",
    "RunnableJob",
    "StartsFrom",
    "StereoFrame",
    "Texture",
    "TextureResolver",
    "TextureSet",
    "TextureSetContext",
    "TextureSetRegistrar",
    "VbenchError",
    "no_texture_sets",
    "pinned_variables",
]
