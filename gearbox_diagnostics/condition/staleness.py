"""When a gear's condition is STALE, and why: the rules, in the order they are checked.

A gear's last verdict stands only while results keep coming. The first rule that holds gives
the reason (the status message of the STALE gear):

1. no message yet on any input topic;
2. every needed input topic silent for more than ``input_timeout`` s of wall time;
3. one needed topic silent that long while the others arrive (the tachometer first: without
   it nothing can be averaged);
4. no complete chunk yet;
5. no tachometer pulse of the gear's shaft for more than ``pulse_timeout`` s of data;
6. no average of the gear yet (how far the first one is);
7. no new average for more than ``stale_averages`` averaging periods of data (an averaging
   period: the revolutions between two results at the latest average's shaft speed).

Rules 1-3 look at wall time (messages stopped), 4-7 at data time (data arrive, but results do
not). Pure Python (no rclpy).
"""

from dataclasses import dataclass


@dataclass(frozen=True)
class StaleLimits:
    """Limits of the stale rules.

    Attributes
    ----------
    input_timeout : float
        s of wall time without messages on an input topic.
    pulse_timeout : float
        s of data without a tachometer pulse of a shaft.
    stale_averages : float
        Averaging periods of data without a new average.
    """

    input_timeout: float
    pulse_timeout: float
    stale_averages: float


@dataclass(frozen=True)
class ShaftProgress:
    """What a shaft's averager has done, as the stale rules see it.

    Attributes
    ----------
    shaft : str
        Shaft name.
    last_pulse : float or None
        Time of its last tachometer pulse since the last restart, s of data (None: none).
    pending : int
        Revolutions collected towards the next average.
    n_average : int
        Revolutions per average.
    revolutions_per_result : int
        Revolutions between two results.
    dropped_total : int
        Revolutions dropped so far.
    """

    shaft: str
    last_pulse: object
    pending: int
    n_average: int
    revolutions_per_result: int
    dropped_total: int


def input_stale_reason(silent, topics, timeout, any_message):
    """Rules 1-3: the input messages stopped.

    Parameters
    ----------
    silent : dict of str to float
        Needed input part (``"accel"``, ``"encoder"``, ``"tach"``) to s of wall time since its
        last message (since the start when it never had one).
    topics : dict of str to str
        Part to topic name.
    timeout : float
        ``input_timeout``, s.
    any_message : bool
        Whether any input message (of any topic) has arrived.

    Returns
    -------
    str or None
        The reason, None when the inputs arrive.
    """
    if not any_message:
        return f"no sensor data yet on {', '.join(sorted(topics[k] for k in silent))}"
    if all(dt > timeout for dt in silent.values()):
        return f"no sensor data for {min(silent.values()):.1f} s"
    for k in sorted(silent, key=lambda k: (k != "tach", k)):
        if silent[k] > timeout:
            what = "no tachometer messages" if k == "tach" else "no messages"
            return (f"{what} on {topics[k]} for {silent[k]:.1f} s while other sensor chunks "
                    f"arrive: nothing can be averaged")
    return None


def gear_stale_reason(progress, latest, stream_start, data_end, limits):
    """Rules 4-7: the data arrive but the gear's results do not.

    Parameters
    ----------
    progress : ShaftProgress
        The gear's shaft.
    latest : object or None
        The gear's latest average (``t_last``: end of its last revolution, s; ``shaft_speed``:
        rev/s), None before the first.
    stream_start : float or None
        Data time of the first sample since the (re)start, s (None: no chunk yet).
    data_end : float or None
        Data time just after the last sample, s (None: no chunk yet).
    limits : StaleLimits
        The limits.

    Returns
    -------
    str or None
        The reason, None when the gear's results are current.
    """
    if data_end is None or stream_start is None:
        return "waiting for complete chunks"
    ref = stream_start if progress.last_pulse is None else max(progress.last_pulse,
                                                               stream_start)
    if data_end - ref > limits.pulse_timeout:
        return (f"no tachometer pulse of shaft {progress.shaft} for {data_end - ref:.1f} s "
                f"of data")
    if latest is None:
        return (f"waiting for the first average ({progress.pending} of "
                f"{progress.n_average} revolutions)")
    period = progress.revolutions_per_result / max(latest.shaft_speed, 1e-9)
    age = data_end - latest.t_last
    if age > limits.stale_averages * period:
        return (f"no new average for {age:.1f} s of data (expected every {period:.1f} s; "
                f"{progress.dropped_total} revolutions dropped)")
    return None
