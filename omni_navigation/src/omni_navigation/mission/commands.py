"""The words of /state_control ("waypoint", "idle") and the filter acting on each command once."""
from __future__ import annotations

import enum
import threading
from collections import deque


class Mode(str, enum.Enum):
    """The words of /state_control and the mode each requests."""

    IDLE = 'idle'
    WAYPOINT = 'waypoint'


ACCEPTED_WORDS = tuple(m.value for m in Mode)


def parse_command(text: str) -> Mode:
    """'waypoint' or 'idle' (case and surrounding blanks ignored); ValueError otherwise, naming
    the accepted words."""
    word = str(text).strip().lower()
    for mode in Mode:
        if word == mode.value:
            return mode
    raise ValueError(f"unknown /state_control command {text!r}: accepted words are "
                     + ', '.join(f"'{w}'" for w in ACCEPTED_WORDS))


class CommandFilter:
    """Turns /state_control messages into commands, each message acted on once.

    The monitors subscribe anew each time IDLE or WAYPOINT_LOOP starts, and a latched publisher
    (``rostopic pub``, the tests, the demo) then delivers its last message again. That copy is
    the first message of a new connection from a latching publisher, and repeats what this
    publisher sent last: it is not a new command, so ``command`` returns None for it (else a
    patrol that ended would start again on the "waypoint" that started it).
    """

    def __init__(self):
        self._lock = threading.Lock()
        self._last: dict[str, str] = {}  # publisher -> the data of its last message handled
        self._connections: deque = deque(maxlen=64)  # connections that delivered a message

    def command(self, data: str, sender: str, connection, latched: bool) -> Mode | None:
        """The Mode requested, or None for a latched copy already handled; ValueError (naming
        the accepted words) for an unknown word."""
        with self._lock:
            first = not any(c is connection for c in self._connections)
            if first:
                self._connections.append(connection)
            if first and latched and self._last.get(sender) == data:
                return None
            self._last[sender] = data
        return parse_command(data)
