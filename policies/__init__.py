"""Policies that map TransGrasp observations to actions."""

from policies.grasp_policy import GraspPolicy
from policies.oracle import OracleGraspPolicy
from policies.scripted_expert import ScriptedExpert
from policies.perceived import (MAX_ACTIONS, PerceivedObject, PerceivedPolicyConfig, Perception,
                                PerceptionGraspPolicy)

__all__ = ["MAX_ACTIONS", "GraspPolicy", "OracleGraspPolicy", "PerceivedObject",
           "PerceivedPolicyConfig", "Perception", "PerceptionGraspPolicy", "ScriptedExpert"]
