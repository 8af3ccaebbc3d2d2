"""Policies that map TransGrasp observations to actions."""

from policies.oracle import OracleGraspPolicy

__all__ = ["OracleGraspPolicy"]
