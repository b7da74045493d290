"""franky-sim's MuJoCo server of one FR3 on a free loopback address, for the tests (run as a script).

    python franky_server.py [--first 127.0.0.N] [--q0 q1 ... q7] [--table-top Z]

It binds libfranka's command port (1337) on the first address from ``--first`` on that is free
(127.0.0.N, N counting up: never beyond loopback), also its state socket, which franky-sim itself
binds to every interface, prints ``ready <address>`` on standard output once it accepts clients, and
serves until SIGTERM or SIGINT. ``--table-top Z`` adds a table, a box whose top is at height Z [m],
under the tool's reach (its top 0.6 m x 0.8 m, centred at x = 0.5 m, y = 0).
"""

from __future__ import annotations

import argparse
import ipaddress
import signal
import socket
import sys
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from types import FrameType

from franky_sim import FrankaRobotServer, SimulationServer
from franky_sim.franka_server import NonBlockingReceiver
from franky_sim.mujoco_simulator import MujocoSimulator

TABLE_CENTRE, TABLE_HALF = (0.5, 0.0), (0.3, 0.4, 0.05)  # [m]


class LoopbackRobotServer(FrankaRobotServer):
    """franky-sim's robot server, its UDP state socket bound to the server's own loopback address."""

    def _setup_udp_connection(self, network_udp_port: int) -> None:
        super()._setup_udp_connection(network_udp_port)
        udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        udp.bind((self.hostname, 0))
        udp.setblocking(False)
        self._FrankaServer__udp_socket.close()  # type: ignore[has-type]
        self._FrankaServer__udp_socket = udp
        self._FrankaServer__udp_receiver = NonBlockingReceiver(udp)


class LoopbackServer(SimulationServer):
    """franky-sim's SimulationServer with :class:`LoopbackRobotServer` for each robot."""

    def init(self) -> None:
        for robot in self.sim.robots:
            server = LoopbackRobotServer(robot, self._remaining_hostname_candidates)
            server.init()
            self.robot_servers.append(server)
        self.sim.start()


def addresses(first: str) -> Iterator[str]:
    """127.0.0.N from ``first`` on, up to 127.255.255.254: loopback only."""
    address = ipaddress.IPv4Address(first)
    if not address.is_loopback:
        raise SystemExit(f"franky_server: {first} is not a loopback address")
    while address < ipaddress.IPv4Address("127.255.255.255"):
        yield str(address)
        address += 1


def add_table(sim: MujocoSimulator, top: float) -> None:
    """A fixed box whose top face is at height ``top`` [m]."""
    (cx, cy), (hx, hy, hz) = TABLE_CENTRE, TABLE_HALF
    body = ET.SubElement(sim.worldbody, "body", name="table", pos=f"{cx} {cy} {top - hz}")
    ET.SubElement(body, "geom", name="table_top", type="box", size=f"{hx} {hy} {hz}", rgba="0.6 0.5 0.4 1")


def stop(signum: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--first", default="127.0.0.2")
    parser.add_argument("--q0", type=float, nargs=7, default=None)
    parser.add_argument("--table-top", type=float, default=None)
    args = parser.parse_args()
    signal.signal(signal.SIGTERM, stop)
    with MujocoSimulator() as sim:
        robot = sim.add_robot(**({"initial_q": args.q0} if args.q0 else {}))
        if args.table_top is not None:
            add_table(sim, args.table_top)
        with LoopbackServer(sim, addresses(args.first)) as server:
            print(f"ready {robot.hostname}", flush=True)
            try:
                server.run_forever()
            except KeyboardInterrupt:
                pass
    sys.exit(0)


if __name__ == "__main__":
    main()
