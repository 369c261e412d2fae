"""Classical vergence baselines (correlation, phase correlation, zero-disparity filter)
and the random policy. Each sees only the two images and states its calibration
belief (the focal length) as a parameter."""

from __future__ import annotations

from vbench import hookimpl
from vbench.api import ControllerRegistrar
from vbench_classic.correlation import Correlation, CorrelationParams
from vbench_classic.phase import PhaseCorrelation, PhaseParams
from vbench_classic.random_policy import RandomPolicy, RandomPolicyParams
from vbench_classic.zdf import ZDFParams, ZeroDisparityFilter

__all__ = ["Correlation", "CorrelationParams", "PhaseCorrelation", "PhaseParams",
           "RandomPolicy", "RandomPolicyParams", "ZDFParams", "ZeroDisparityFilter"]


@hookimpl
def vbench_register_controllers(register: ControllerRegistrar) -> None:
    register("random", RandomPolicy.from_params, params=RandomPolicyParams,
             description="uniform over the 11 actions: the paper's reference (~7.5 deg AME)")
    register("correlation", Correlation, params=CorrelationParams,
             description="ZNCC template matching along the row, sub-pixel peak")
    register("phase", PhaseCorrelation, params=PhaseParams,
             description="phase correlation of the Hann-windowed fovea (cepstral family)")
    register("zdf", ZeroDisparityFilter, params=ZDFParams,
             description="zero-disparity filter (virtual horopter), centre-weighted")
