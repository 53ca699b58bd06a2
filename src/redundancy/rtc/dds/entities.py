"""Cyclone DDS entities at a low level: deleting them now, their matched counts, and taking
samples as CDR bytes without decoding them (what lets the transport refuse a foreign writer's
sample by its size before it is deserialized)."""

from __future__ import annotations

import logging
from typing import Any

from cyclonedds._clayer import ddspy_take
from cyclonedds.core import DDSException, InstanceState, SampleState, ViewState
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader

__all__ = [
    "ANY_SAMPLE",
    "TAKE_BATCH",
    "delete_entity",
    "publications_matched",
    "subscriptions_matched",
    "take_serialized",
]

logger = logging.getLogger("redundancy.rtc.dds")

TAKE_BATCH = 64
"""Samples taken at once."""
ANY_SAMPLE = SampleState.Any | ViewState.Any | InstanceState.Any
"""Every sample, read or not, of any instance."""


def delete_entity(entity: Any) -> None:
    """Delete a Cyclone DDS entity now (its Python wrapper forgets it, so no second delete)."""
    if entity is None:
        return
    try:
        children = entity.get_children()
    except (DDSException, AttributeError):
        children = []
    for child in children:
        if child is not None:
            delete_entity(child)
    try:
        entity.__del__()
    except Exception:  # an entity already gone in C
        logger.debug("deleting %r failed", entity, exc_info=True)


def publications_matched(writer: DataWriter[Any]) -> int:
    """Readers matched by ``writer`` now."""
    status = writer.get_publication_matched_status()  # type: ignore[no-untyped-call]
    return int(status.current_count)


def subscriptions_matched(reader: DataReader[Any]) -> int:
    """Writers matched by ``reader`` now."""
    status = reader.get_subscription_matched_status()  # type: ignore[no-untyped-call]
    return int(status.current_count)


def take_serialized(reader: DataReader[Any]) -> tuple[list[bytes], bool]:
    """Take up to ``TAKE_BATCH`` samples of ``reader`` as their CDR bytes (with the encapsulation
    header), without decoding them — what ``DataReader.take`` does before it deserializes
    (cyclonedds 0.10–11) — and whether that was all. Samples without data (disposals) are
    left out."""
    taken = ddspy_take(reader._ref, ANY_SAMPLE, TAKE_BATCH)
    if isinstance(taken, int):
        raise DDSException(taken, f"Occurred while taking data in {reader!r}")
    return [data for data, info in taken if info.valid_data], len(taken) < TAKE_BATCH
