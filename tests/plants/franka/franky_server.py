"""franky-sim's MuJoCo server of one FR3 on a free loopback address, for the tests (run as a script).

    python franky_server.py [--first 127.0.0.N] [--q0 q1,...,q7] [--table-top Z] [--contact-log PATH]

It binds libfranka's command port (1337) on the first address from ``--first`` on that is free
(127.0.0.N, N counting up: never beyond loopback), also its state socket, which franky-sim itself
binds to every interface, prints ``ready <address>`` on standard output once it accepts clients, and
serves until SIGTERM or SIGINT. ``--table-top Z`` adds a table, a box whose top is at height Z [m],
under the tool's reach (its top 0.6 m x 0.8 m, centred at x = 0.5 m, y = 0); ``--contact-log PATH``
writes, once the server stops, MuJoCo's own record of the press: per simulation step, the client's
connection (0, 1, ... in order), the robot's time in it [s] (libfranka's ``RobotState.time``: the
state's message id, in ms) and the table's normal force on the arm [N], the sum of
``mj_contactForce`` over the table's contacts (PATH.npy, shape (N, 3)).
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

import mujoco
import numpy as np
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


class ContactLog(MujocoSimulator):
    """franky-sim's MuJoCo simulator that records, after each step, the table's normal force on the arm."""

    def __init__(self) -> None:
        super().__init__()
        self.log: list[tuple[float, float, float]] = []
        self.server: FrankaRobotServer | None = None  # whose message ids give the robot's time
        self._connection, self._last_id = 0, -1

    def _step(self) -> None:
        super()._step()
        message = self.server._FrankaServer__message_id if self.server is not None else 0
        if message < self._last_id:
            self._connection += 1
        self._last_id = message
        model, data = self.model, self.data
        table = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "table_top")
        wrench = np.zeros(6)
        normal = 0.0
        for i in range(data.ncon):
            contact = data.contact[i]
            if table in (contact.geom1, contact.geom2):
                mujoco.mj_contactForce(model, data, i, wrench)
                normal += wrench[0]  # along the contact's normal, in its own frame: the press
        self.log.append((self._connection, 1e-3 * message, normal))


def add_table(sim: MujocoSimulator, top: float) -> None:
    """A fixed box whose top face is at height ``top`` [m]."""
    (cx, cy), (hx, hy, hz) = TABLE_CENTRE, TABLE_HALF
    body = ET.SubElement(sim.worldbody, "body", name="table", pos=f"{cx} {cy} {top - hz}")
    ET.SubElement(
        body, "geom", name="table_top", type="box", size=f"{hx} {hy} {hz}", rgba="0.6 0.5 0.4 1",
        priority="1", friction="0 0 0", condim="1",
    )  # fmt: skip


def stop(signum: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--first", default="127.0.0.2")
    parser.add_argument("--q0", type=lambda s: [float(x) for x in s.split(",")], default=None)
    parser.add_argument("--table-top", type=float, default=None)
    parser.add_argument("--contact-log", default=None)
    args = parser.parse_args()
    signal.signal(signal.SIGTERM, stop)
    with ContactLog() as sim:
        robot = sim.add_robot(**({"initial_q": args.q0} if args.q0 else {}))
        if args.table_top is not None:
            add_table(sim, args.table_top)
        with LoopbackServer(sim, addresses(args.first)) as server:
            sim.server = server.robot_servers[0]
            print(f"ready {robot.hostname}", flush=True)
            try:
                server.run_forever()
            except KeyboardInterrupt:
                pass
        if args.contact_log:
            np.save(args.contact_log, np.array(sim.log, dtype=float).reshape(-1, 3))
    sys.exit(0)


if __name__ == "__main__":
    main()
