"""The one did-you-mean of the suite."""
from __future__ import annotations

import difflib
from collections.abc import Iterable


def did_you_mean(word, choices: Iterable, *, listing: bool = False) -> str:
    """`` (did you mean 'x'?)`` for the closest choice; with ``listing``, the choices when none is close."""
    options = [str(c) for c in choices]
    close = difflib.get_close_matches(str(word), options, n=1, cutoff=0.6)
    if close:
        return f" (did you mean '{close[0]}'?)"
    if listing and options:
        return f" (one of: {', '.join(options)})"
    return ""
