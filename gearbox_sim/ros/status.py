"""``/diagnostics`` statuses of the nodes: ``diagnostic_msgs/DiagnosticStatus`` from plain values.

A node decides a level (``"OK"``, ``"WARN"``, ``"ERROR"``), a message and a dict of values; the
functions here turn them into the messages, with floats to 6 significant digits.
"""

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

#: level name -> DiagnosticStatus level
LEVELS = {"OK": DiagnosticStatus.OK, "WARN": DiagnosticStatus.WARN,
          "ERROR": DiagnosticStatus.ERROR}


def key_values(values):
    """Return ``diagnostic_msgs/KeyValue`` items of a dict (floats to 6 significant digits)."""
    out = []
    for k, v in values.items():
        text = f"{v:.6g}" if isinstance(v, float) else str(v)
        out.append(KeyValue(key=k, value=text))
    return out


def expand_sequences(values):
    """Return ``values`` with each list or tuple value split into ``name[i]`` items."""
    flat = {}
    for k, v in values.items():
        if isinstance(v, (list, tuple)):
            for i, x in enumerate(v):
                flat[f"{k}[{i}]"] = x
        else:
            flat[k] = v
    return flat


def diagnostic_status(name, level, message, hardware_id, values):
    """Return a ``DiagnosticStatus``.

    Parameters
    ----------
    name : str
        ``"<node>: <what>"``.
    level : str
        A key of :data:`LEVELS`.
    message : str
    hardware_id : str
    values : dict
        Shown as key/value pairs (:func:`key_values`).
    """
    return DiagnosticStatus(level=LEVELS[level], name=name, message=message,
                            hardware_id=hardware_id, values=key_values(values))


def diagnostic_array(statuses, clock):
    """Return a ``DiagnosticArray`` of ``statuses`` stamped with ``clock``'s time now."""
    msg = DiagnosticArray(status=list(statuses))
    msg.header.stamp = clock.now().to_msg()
    return msg
