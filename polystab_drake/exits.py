"""The command line's exit statuses and its one-line messages on stderr, one rule for every
command (`polystab_drake.cli` and the hardware commands, `polystab_drake.hardware.commands`)."""

from __future__ import annotations

import sys

EXIT_USAGE = 2
EXIT_SAFETY_STOP = 3
EXIT_INTERRUPTED = 130


def Fail(error, status: int = EXIT_USAGE) -> int:
    """One line on stderr, the first of `error`'s message (its repr when it has none):
    ``polystab: error: ...``, or ``polystab: stopped: ...`` for a safety stop; returns
    `status`."""
    message = str(error).strip().splitlines()[0] if str(error).strip() else repr(error)
    print(
        f"polystab: {'stopped' if status == EXIT_SAFETY_STOP else 'error'}: {message}",
        file=sys.stderr,
    )
    return status


def Interrupted(detail: str = "") -> int:
    """``polystab: interrupted`` on stderr, then `detail` if any (what was written, or
    when); returns `EXIT_INTERRUPTED`."""
    print(f"polystab: interrupted {detail}".rstrip(), file=sys.stderr)
    return EXIT_INTERRUPTED
