"""Settings and QoS of the DDS transport: :class:`DdsOptions` (namespace, domain, variant,
service time-out, from the environment), the limits on what is decoded, and the QoS of data,
request and reply topics (see :mod:`redundancy.rtc.dds.transport`)."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from cyclonedds.qos import Policy, Qos
from cyclonedds.util import duration

from redundancy.rtc.dds.naming import normalize_namespace
from redundancy.rtc.ports import ConnectorPolicy

__all__ = [
    "DEFAULT_SERVICE_TIMEOUT_S",
    "ENV_DOMAIN",
    "ENV_NAMESPACE",
    "ENV_TIMED",
    "ENV_TIMEOUT",
    "MAX_DOMAIN_ID",
    "MAX_REQUEST_BYTES",
    "REPLY_QOS",
    "REQUEST_QOS",
    "SAMPLE_OVERHEAD_BYTES",
    "SERVICE_DEPTH",
    "DdsOptions",
    "data_qos",
    "history_depth",
    "nanoseconds",
]

DEFAULT_SERVICE_TIMEOUT_S = 1.0
ENV_NAMESPACE = "REDUNDANCY_DDS_NAMESPACE"
ENV_DOMAIN = "REDUNDANCY_DDS_DOMAIN"
ENV_TIMED = "REDUNDANCY_DDS_TIMED"
ENV_TIMEOUT = "REDUNDANCY_DDS_TIMEOUT_S"
MAX_DOMAIN_ID = 232
SERVICE_DEPTH = 16
SAMPLE_OVERHEAD_BYTES = 1024
"""What a data sample may hold besides its numbers [bytes]: the encapsulation header, the
stamp, a layout of a few labelled dimensions. A sample larger than this plus 8 bytes per number
of its in-port's ``max_length`` is refused undecoded."""
MAX_REQUEST_BYTES = 1 << 16
"""The largest service request decoded [bytes] (a ``RedundancyConfig`` request is about 300);
a larger one gets a ``BAD_REQUEST`` reply undecoded."""
_TRUE = {"1", "true", "yes", "on"}


def nanoseconds(seconds: float) -> int:
    """``seconds`` as non-negative integer nanoseconds (Cyclone DDS durations)."""
    return max(0, int(seconds * 1e9))


@dataclass(frozen=True)
class DdsOptions:
    """Settings of a :class:`DdsTransport`.

    Attributes:
        namespace: prefix of every topic name (``""``: none; ROS 2 tokens separated by ``/``).
        domain_id: the DDS domain (0–232; ROS 2's ``ROS_DOMAIN_ID``).
        timed: carry data ports as ``TimedFloat64MultiArray`` (with the writer's stamp)
            instead of ROS 2's ``Float64MultiArray`` (without).
        service_timeout_s: how long a service call waits for a provider to be discovered and
            then for its reply, seconds.
    """

    namespace: str = ""
    domain_id: int = 0
    timed: bool = False
    service_timeout_s: float = DEFAULT_SERVICE_TIMEOUT_S

    def __post_init__(self) -> None:
        object.__setattr__(self, "namespace", normalize_namespace(self.namespace))
        domain = self.domain_id
        if isinstance(domain, bool) or not isinstance(domain, int):
            raise ValueError(f"domain_id must be an integer, got {domain!r}")
        if not 0 <= domain <= MAX_DOMAIN_ID:
            raise ValueError(f"domain_id must be in 0..{MAX_DOMAIN_ID}, got {domain}")
        timeout = self.service_timeout_s
        if not (isinstance(timeout, int | float) and math.isfinite(timeout) and timeout > 0):
            raise ValueError(f"service_timeout_s must be a positive number, got {timeout!r}")

    @classmethod
    def from_env(cls, environ: Mapping[str, str] | None = None, **overrides: Any) -> DdsOptions:
        """Options from the environment, then ``overrides`` (keyword = attribute).

        ``REDUNDANCY_DDS_NAMESPACE``; ``REDUNDANCY_DDS_DOMAIN`` (else ``ROS_DOMAIN_ID``, else 0);
        ``REDUNDANCY_DDS_TIMED`` (``true``/``false``); ``REDUNDANCY_DDS_TIMEOUT_S``.
        """
        env = os.environ if environ is None else environ
        values: dict[str, Any] = {}
        if env.get(ENV_NAMESPACE):
            values["namespace"] = env[ENV_NAMESPACE]
        domain = env.get(ENV_DOMAIN) or env.get("ROS_DOMAIN_ID")
        if domain:
            try:
                values["domain_id"] = int(domain)
            except ValueError:
                raise ValueError(f"invalid DDS domain id {domain!r}: expected 0..232") from None
        if env.get(ENV_TIMED):
            values["timed"] = env[ENV_TIMED].strip().lower() in _TRUE
        if env.get(ENV_TIMEOUT):
            values["service_timeout_s"] = float(env[ENV_TIMEOUT])
        values.update(overrides)
        return cls(**values)


def data_qos(depth: int) -> Qos:
    """QoS of the data readers and writers: reliable, transient local, keep last ``depth``."""
    return Qos(
        Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
        Policy.Durability.TransientLocal,
        Policy.History.KeepLast(depth),
    )


REQUEST_QOS = Qos(
    Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
    Policy.Durability.Volatile,
    Policy.History.KeepLast(SERVICE_DEPTH),
)
REPLY_QOS = Qos(
    Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
    Policy.Durability.TransientLocal,
    Policy.History.KeepLast(SERVICE_DEPTH),
)


def history_depth(policy: ConnectorPolicy) -> int:
    """The history depth a connector policy needs (its fifo length, or 1 for newest)."""
    return policy.length if policy.kind == "fifo" else 1
