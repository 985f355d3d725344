"""Errors a user can act on: they name the file, the field and the line."""

from __future__ import annotations


class SpecError(Exception):
    """Bad input: printed as one line per problem, exit code 2."""

    def __init__(self, file: str, field: str, message: str, line: int | None = None) -> None:
        super().__init__(message)
        self.file = file
        self.field = field
        self.message = message
        self.line = line

    def __str__(self) -> str:
        where = f"{self.file}:{self.line}" if self.line else self.file
        field = f" {self.field}:" if self.field else ""
        return f"{where}:{field} {self.message}"


class SpecErrors(Exception):
    """Several problems found in one pass, so a user fixes them all at once."""

    def __init__(self, errors: list[SpecError], notes: tuple[str, ...] = ()) -> None:
        super().__init__("\n".join([*(str(e) for e in errors), *notes]))
        self.errors = errors
        self.notes = notes  # what was not checked because of these errors, printed after them
