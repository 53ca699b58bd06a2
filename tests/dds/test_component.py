"""``redundancy component`` and the distributed launcher: two components in two processes,
a clean stop, a restart, bad input; and ``build_node``'s wiring."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from redundancy.apps import cli, distributed
from redundancy.apps import component as component_app
from redundancy.apps import session as run_session
from redundancy.rtc import Clock, ComponentState, ServiceUnavailable, read_system_file
from redundancy.rtc.dds import (
    STATE_CODES,
    STATE_PORT,
    DdsOptions,
    DdsTransport,
    build_node,
    monitor,
)

from . import toys
from .helpers import LOADED_S

ROOT = Path(__file__).resolve().parents[2]
TOY_SYSTEM = Path(__file__).with_name("data") / "toy_system.yaml"
IMPORTS = ["tests.dds.toys"]


def _env() -> dict[str, str]:
    path = os.environ.get("PYTHONPATH", "")
    return {**os.environ, "PYTHONPATH": f"{ROOT}{os.pathsep}{path}" if path else str(ROOT)}


def _launch(namespace: str, tmp_path: Path, **options: Any) -> dict[str, Any]:
    return distributed.launch(
        TOY_SYSTEM,
        namespace,
        imports=IMPORTS,
        log_dir=tmp_path / "logs",
        env=_env(),
        cwd=ROOT,
        ready_timeout_s=30.0,
        **options,
    )


@pytest.fixture
def observer(domain: int, namespace: str) -> Iterator[tuple[DdsTransport, dict[str, Any]]]:
    with DdsTransport(Clock(), DdsOptions(namespace=namespace, domain_id=domain), local=[]) as dds:
        ports = monitor(read_system_file(TOY_SYSTEM), dds, extra=["Source.status_out"])
        yield dds, ports


def test_two_components_in_two_processes(
    observer: tuple[DdsTransport, dict[str, Any]], namespace: str, tmp_path: Path
) -> None:
    dds, ports = observer
    processes = _launch(namespace, tmp_path, params={"Source": {"gain": 10.0}})
    try:
        assert set(processes) == {"Source", "Relay"}
        assert len({p.pid for p in processes.values()} | {os.getpid()}) == 3
        assert distributed.pids(processes) == {n: p.pid for n, p in processes.items()}
        source, relay, status = (
            ports["Source.value_out"],
            ports["Relay.value_out"],
            ports["Source.status_out"],
        )
        # the relay echoes the source's counter (gain 10 set by --param), and the source's
        # service call to the relay succeeded (ReturnID.id 0 on status_out)
        assert dds.wait_until(lambda: status.latest is not None and relay.latest is not None, 15)
        assert status.latest.value.data == (0.0, 1.0)
        k, stamp, age = relay.latest.value.data
        assert k % 10.0 == 0.0 and k > 0
        assert 0.0 <= age < 1.0  # the relay's input was fresh (stale after 0.2 s, below)
        assert source.latest.value.data[0] >= k
        # shared time base: both clocks read seconds since the launch
        assert 0.0 < stamp < 30.0
        # each process announces its component's lifecycle state (ACTIVE = 2) and pid
        states = {name: dds.observe(f"{name}.{STATE_PORT}") for name in processes}
        assert dds.wait_until(lambda: all(p.latest for p in states.values()), 5)
        for name, port in states.items():
            assert port.latest.value.data == (
                STATE_CODES[ComponentState.ACTIVE],
                processes[name].pid,
            )
    finally:
        codes = distributed.shutdown(processes)
    assert codes == {"Source": 0, "Relay": 0}
    log = (tmp_path / "logs" / "Relay.log").read_text()
    assert "stopped on SIGTERM" in log


def test_restarting_a_component_brings_its_data_back(
    observer: tuple[DdsTransport, dict[str, Any]], namespace: str, tmp_path: Path
) -> None:
    dds, ports = observer
    relay_out = ports["Relay.value_out"]
    processes = _launch(namespace, tmp_path)
    try:
        assert dds.wait_until(
            lambda: relay_out.latest is not None and relay_out.latest.value.data[0] >= 20, 15
        )
        processes["Source"].send_signal(signal.SIGKILL)
        processes["Source"].wait(5)
        dds.poll()
        time.sleep(0.3)
        dds.poll()
        k_stale = relay_out.latest.value.data[0]
        time.sleep(0.2)
        dds.poll()  # the relay keeps running and repeats its newest input, which ages
        k_again, _, age = relay_out.latest.value.data
        assert k_again == k_stale and age > 0.15
        assert processes["Relay"].poll() is None
        started = time.monotonic()
        processes.update(_launch(namespace, tmp_path, components=["Source"]))
        launched = time.monotonic() - started
        # fresh data from the new source (it counts from 1 again) soon after its start
        assert dds.wait_until(
            lambda: (
                relay_out.latest.value.data[0] < k_stale and relay_out.latest.value.data[2] < 1.0
            ),
            LOADED_S,
        ), launched
    finally:
        codes = distributed.shutdown(processes)
    assert codes == {"Source": 0, "Relay": 0}


def test_a_duration_ends_the_process(domain: int, namespace: str) -> None:
    command = distributed.component_command(
        TOY_SYSTEM, "Relay", namespace=namespace, duration_s=0.3, imports=IMPORTS
    )
    done = subprocess.run(command, env=_env(), cwd=ROOT, capture_output=True, timeout=6 * LOADED_S)
    assert done.returncode == 0, done.stderr.decode()
    assert b"stopped after its duration: 30 steps" in done.stderr


def test_the_start_barrier_waits_then_starts_or_stops(
    observer: tuple[DdsTransport, dict[str, Any]], namespace: str
) -> None:
    dds, _ = observer
    alone = distributed.component_command(
        TOY_SYSTEM, "Relay", namespace=namespace, duration_s=0.1, imports=IMPORTS, wait_peers_s=0.5
    )
    done = subprocess.run(alone, env=_env(), cwd=ROOT, capture_output=True, timeout=6 * LOADED_S)
    assert done.returncode == 0, done.stderr.decode()
    warning = done.stderr.decode()
    assert "starting after 0.5 s without" in warning
    for missing in ("Relay.value_in ← rt/", "Relay.cfg ← Source.cfg", "component Source"):
        assert missing in warning
    # SIGTERM while it waits for its peers: a prompt, clean exit
    waiting = distributed.component_command(
        TOY_SYSTEM, "Relay", namespace=namespace, imports=IMPORTS, wait_peers_s=30.0
    )
    process = subprocess.Popen(waiting, env=_env(), cwd=ROOT, stderr=subprocess.PIPE)
    try:
        state = dds.observe(f"Relay.{STATE_PORT}")
        # bounds for a loaded machine (the process imports everything first; 15 s once ran out)
        assert dds.wait_until(lambda: state.latest is not None, 6 * LOADED_S)
        assert state.latest.value.data[0] == STATE_CODES[ComponentState.INACTIVE]
        started = time.monotonic()
        process.send_signal(signal.SIGTERM)
        assert process.wait(LOADED_S) == 0
        assert time.monotonic() - started < LOADED_S
    finally:
        if process.poll() is None:
            process.kill()
        process.wait(5)
        if process.stderr is not None:
            process.stderr.close()


def test_bad_input_exits_with_status_2(
    domain: int, namespace: str, capsys: pytest.CaptureFixture[str]
) -> None:
    toy = ["--system", str(TOY_SYSTEM), "--import", IMPORTS[0], "--namespace", namespace]
    cases = [
        (["Nobody", *toy], "no component 'Nobody' (components: Source, Relay)"),
        (["Source", "--system", "/no/such/file.yaml"], "cannot read system file"),
        (["Source", *toy, "--param", "x=1"], "ToySource has no parameter 'x'"),
        (["Source", *toy, "--param", "gain"], "expected KEY=VALUE"),
        (["Source", *toy, "--setup", "nothing"], "MODULE:FUNCTION"),
        (["Source", *toy, "--namespace", "1bad"], "invalid DDS namespace"),
    ]
    for argv, message in cases:
        assert cli.main(["component", *argv]) == 2, argv
        assert message in capsys.readouterr().err


def test_build_node_wires_only_the_hosted_component(domain: int, namespace: str) -> None:
    description = read_system_file(TOY_SYSTEM)
    with DdsTransport(
        Clock(), DdsOptions(namespace=namespace, domain_id=domain), local=["Source"]
    ) as dds:
        system = build_node(description, "Source", dds, config={"gain": 2.0})
        source = system["Source"]
        assert isinstance(source, toys.ToySource) and source.gain == 2.0
        assert [c.name for c in system.components] == ["Source"]
        assert dds.topics == {
            f"rt/{namespace}/Source/value_out": "std_msgs::msg::dds_::Float64MultiArray_",
            f"rt/{namespace}/Source/status_out": "std_msgs::msg::dds_::Float64MultiArray_",
            f"rt/{namespace}/Relay/value_out": "std_msgs::msg::dds_::Float64MultiArray_",
            f"rq/{namespace}/Relay/cfgRequest": "redundancy::srv::dds_::RedundancyConfig_Request_",
            f"rr/{namespace}/Relay/cfgReply": "redundancy::srv::dds_::RedundancyConfig_Response_",
        }
        assert source.cfg.provider_name == "Relay.cfg"
        channel = source.cfg.channel
        assert channel is not None
        channel.timeout_s = 0.2  # type: ignore[attr-defined]
        with pytest.raises(ServiceUnavailable, match=r"no RedundancyConfig provider Relay\.cfg"):
            source.cfg.call("select_mode", 1, 1, True)


def test_params_are_yaml_values() -> None:
    assert component_app.parse_params(["a=1e-3", "b=[1, 2]", "c=text", "d=true", "e="]) == {
        "a": 0.001,
        "b": [1, 2],
        "c": "text",
        "d": True,
        "e": "",
    }
    with pytest.raises(ValueError, match="KEY=VALUE"):
        component_app.parse_params(["=1"])


def test_aligned_slots_follow_the_execution_order() -> None:
    description = read_system_file(run_session.SYSTEM_FILE)
    order = list(description.order)
    offsets = [component_app.slot_offset_s(description, name, 0.01) for name in order]
    assert offsets == pytest.approx([0.002 * i for i in range(len(order))])
    args = cli.build_parser().parse_args(
        ["component", "Planner", "--epoch", "1.5", "--align", "--slot", "0.4"]
    )
    assert (args.align, args.slot, args.epoch) == (True, 0.4, 1.5)
    for bad in ("1.0", "-0.1", "half"):
        with pytest.raises(SystemExit):
            cli.build_parser().parse_args(["component", "Planner", "--slot", bad])
    command = distributed.component_command(
        "system.yaml", "Planner", epoch=2.0, align=True, slot=0.5
    )
    assert command[command.index("--epoch") :][:5] == ["--epoch", "2.0", "--align", "--slot", "0.5"]
