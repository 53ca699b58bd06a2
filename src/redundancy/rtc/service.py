"""Service ports: a provided interface and the consumer side that calls it.

As in OpenRTM, a service port is named by the component (``toRedundancy``) and typed by an
interface name (``RedundancyConfig``); a consumer connects to a provider of the same
interface. The consumer calls operations through a :class:`ServiceChannel` opened by the
transport (in-process: a direct method call on the provider's implementation), so a
component does not know where its provider lives.

Exceptions raised by the provider's operation propagate to the caller unchanged.
"""

from __future__ import annotations

from typing import Any, Generic, Protocol, TypeVar, cast

from redundancy.rtc.errors import ServiceUnavailable
from redundancy.rtc.naming import OwnedPort

InterfaceT = TypeVar("InterfaceT")


class ServiceChannel(Protocol):
    """What a transport gives a consumer to reach its provider."""

    def call(self, operation: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
        """Invoke ``operation`` on the provider and return its result."""
        ...

    def close(self) -> None:
        """Release the channel; calls after this are an error of the caller."""
        ...


class _ServicePort(OwnedPort):
    """What both service ports share: a name, the interface and the owning component's name."""

    def __init__(self, name: str, interface: str, owner: str = "") -> None:
        super().__init__("service port", name, owner)
        self.interface = interface

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.full_name!r}, {self.interface!r})"


class ProvidedService(_ServicePort, Generic[InterfaceT]):
    """The provider side: ``implementation`` is the object whose methods are the operations."""

    direction = "provided"

    def __init__(
        self, name: str, interface: str, implementation: InterfaceT, owner: str = ""
    ) -> None:
        super().__init__(name, interface, owner)
        self.implementation = implementation


class RequiredService(_ServicePort, Generic[InterfaceT]):
    """The consumer side of a service port.

    Call an operation with :meth:`call` (``port.call("selectMode", 0, "DUAL", True)``) or,
    typed, through :attr:`proxy` (``port.proxy.selectMode(0, "DUAL", True)``). Both raise
    :class:`ServiceUnavailable` while the port is not connected.
    """

    direction = "required"

    def __init__(self, name: str, interface: str, owner: str = "") -> None:
        super().__init__(name, interface, owner)
        self.channel: ServiceChannel | None = None
        self.provider_name: str | None = None
        """``'Component.port'`` of the provider while connected."""

    @property
    def connected(self) -> bool:
        """Whether the port is bound to a provider."""
        return self.channel is not None

    def bind(self, channel: ServiceChannel, provider_name: str) -> None:
        """Attach a channel opened by a transport (:func:`~redundancy.rtc.connect_service` does)."""
        self.channel = channel
        self.provider_name = provider_name

    def unbind(self) -> None:
        """Close and forget the channel."""
        if self.channel is not None:
            self.channel.close()
        self.channel = None
        self.provider_name = None

    def call(self, operation: str, *args: Any, **kwargs: Any) -> Any:
        """Invoke ``operation`` on the connected provider and return its result."""
        if self.channel is None:
            raise ServiceUnavailable(
                f"service port {self.full_name!r} ({self.interface}) is not connected: "
                f"cannot call {operation!r}"
            )
        return self.channel.call(operation, args, kwargs)

    @property
    def proxy(self) -> InterfaceT:
        """An object with the interface's operations as methods, calling through the port."""
        return cast(InterfaceT, _Proxy(self))


class _Proxy:
    __slots__ = ("_port",)

    def __init__(self, port: RequiredService[Any]) -> None:
        self._port = port

    def __getattr__(self, operation: str) -> Any:
        if operation.startswith("__"):
            raise AttributeError(operation)
        port = self._port

        def call(*args: Any, **kwargs: Any) -> Any:
            return port.call(operation, *args, **kwargs)

        call.__name__ = operation
        return call
