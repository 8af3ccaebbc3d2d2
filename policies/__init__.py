"""Policies that map TransGrasp observations to actions."""

from policies.oracle import OracleGraspPolicy
from policies.perception import MAX_ACTIONS, PerceivedObject, Perception, PerceptionGraspPolicy

__all__ = ["MAX_ACTIONS", "OracleGraspPolicy", "PerceivedObject", "Perception",
           "PerceptionGraspPolicy"]
