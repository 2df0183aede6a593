"""The user-facing error: one line naming the file, the field and what was expected."""


class SceneError(ValueError):
    """Bad input. ``str(err)`` is the one line the CLI prints before exiting with code 2."""

    def __init__(self, message: str, source: str | None = None, field: str | None = None):
        self.source = source
        self.field = field
        self.detail = message
        parts = [p for p in (source, field) if p]
        super().__init__(_printable(": ".join(parts + [message])))


def _printable(s: str) -> str:
    """Control characters (a newline in a key, in a file's name) written as escapes, so the
    message stays one line."""
    return s if s.isprintable() else "".join(c if c.isprintable() else repr(c)[1:-1]
                                             for c in s)


class SceneWarning(UserWarning):
    """A scene that renders but is almost certainly not what was meant (no objects and no
    lights): the CLI prints it as one line ``scanray: warning: FILE: ...``."""
