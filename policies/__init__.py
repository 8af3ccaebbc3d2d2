"""Policies that map TransGrasp observations to actions."""

from policies.oracle import OracleGraspPolicy
from policies.perception import PerceivedObject, Perception, PerceptionGraspPolicy

__all__ = ["OracleGraspPolicy", "PerceivedObject", "Perception", "PerceptionGraspPolicy"]
