"""The root of every error BIRS raises on purpose.

The command line catches :class:`BirsError` and prints its message on one line; anything else
is a bug and keeps its traceback.
"""


class BirsError(Exception):
    """An error with a message meant for the person at the keyboard."""
