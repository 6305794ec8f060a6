"""Test helper: every log message of every node, this test's own included.

``LogWatch()`` (after rospy.init_node) collects (level, node name, text) of each message on
/rosout (published by every node) and of this process's own rospy log records (a node does not
receive its own /rosout messages). ``matching(level, *words)``: the texts at or above ``level``
(rosgraph_msgs/Log levels) that contain any of ``words``.
"""
import logging
import threading

import rospy
from rosgraph_msgs.msg import Log

_LEVELS = {logging.DEBUG: Log.DEBUG, logging.INFO: Log.INFO, logging.WARNING: Log.WARN,
           logging.ERROR: Log.ERROR, logging.CRITICAL: Log.FATAL}


class LogWatch(logging.Handler):
    def __init__(self):
        super().__init__()
        self.mutex = threading.Lock()
        self.messages: list[tuple[int, str, str]] = []
        self.me = rospy.get_name()
        rospy.Subscriber("/rosout", Log, self.on_log, queue_size=200)
        logging.getLogger("rosout").addHandler(self)

    def on_log(self, msg: Log):
        if msg.name != self.me:
            with self.mutex:
                self.messages.append((msg.level, msg.name, msg.msg))

    def emit(self, record: logging.LogRecord):
        with self.mutex:
            self.messages.append((_LEVELS.get(record.levelno, Log.INFO), self.me,
                                  record.getMessage()))

    def matching(self, level: int, *words: str) -> list[str]:
        with self.mutex:
            return [f"{name}: {text}" for lvl, name, text in self.messages
                    if lvl >= level and any(w in text for w in words)]
