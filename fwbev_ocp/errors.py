"""Error types shared by the library and the command-line tools.

A :class:`UserError` is a problem with what the user gave (a file, a key, a value): command-line tools print its
one-line message and exit with status 2. Any other exception is an internal failure (exit status 1).
"""


class UserError(Exception):
    """Bad input from the user; the message names what is wrong (file, key, row, allowed range)."""
