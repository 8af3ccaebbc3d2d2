"""The one error a bad object definition raises."""

from __future__ import annotations

from transgrasp_env.errors import TransGraspError


class ObjectDefinitionError(TransGraspError, ValueError):
    """A definition file that cannot be used: names the file, the field and what was expected."""

    def __init__(self, source: str, field: str, message: str) -> None:
        self.source = source
        self.field = field
        super().__init__(f"{source}: {field}: {message}")
