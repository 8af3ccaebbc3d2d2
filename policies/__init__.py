"""Policies that map TransGrasp observations to actions."""

__all__: list[str] = []
