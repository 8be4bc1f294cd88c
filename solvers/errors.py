"""Errors the engine and the adapters raise: one clear sentence each, shown in the UI as a report
and on the CLI as one line (never a traceback)."""


class WalkerError(Exception):
    """Bad input or an impossible request: the message says what and, where it can, where."""


class UnwalkableError(WalkerError):
    """The route crosses terrain the walker cannot walk; `problems` lists each place found."""

    def __init__(self, message, problems=()):
        super().__init__(message)
        self.problems = list(problems)
